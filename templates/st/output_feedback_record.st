(* Output feedback: shift the history by one step, newest first, and record y(k) and
   the input returned. *)
FOR i := PAST - 1 TO 1 BY -1 DO
    FOR j := 0 TO NY - 1 DO
        y_past[i, j] := y_past[i - 1, j];
    END_FOR;
    FOR j := 0 TO NU - 1 DO
        u_past[i, j] := u_past[i - 1, j];
    END_FOR;
END_FOR;
IF PAST > 0 THEN
    FOR j := 0 TO NY - 1 DO
        y_past[0, j] := y[j];
    END_FOR;
    FOR j := 0 TO NU - 1 DO
        u_past[0, j] := u[j];
    END_FOR;
END_IF;
