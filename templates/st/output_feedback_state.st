(* Output feedback: the history (reset, or the applied input recorded), then the state
   x = T z with the history z = [y(k), y(k-1), .., y(k-PAST), u(k-1), .., u(k-PAST)], each entry
   summed from the first term, as the C step function does. *)
IF reset THEN
    FOR i := 0 TO PAST - 1 DO
        FOR j := 0 TO NY - 1 DO
            y_past[i, j] := y_init[i, j];
        END_FOR;
        FOR j := 0 TO NU - 1 DO
            u_past[i, j] := u_init[i, j];
        END_FOR;
    END_FOR;
END_IF;
IF use_applied AND PAST > 0 THEN
    FOR j := 0 TO NU - 1 DO
        u_past[0, j] := u_applied[j];
    END_FOR;
END_IF;
FOR j := 0 TO NY - 1 DO
    history[j] := y[j];
END_FOR;
FOR i := 0 TO PAST - 1 DO
    FOR j := 0 TO NY - 1 DO
        history[(i + 1) * NY + j] := y_past[i, j];
    END_FOR;
    FOR j := 0 TO NU - 1 DO
        history[(PAST + 1) * NY + i * NU + j] := u_past[i, j];
    END_FOR;
END_FOR;
FOR i := 0 TO NX - 1 DO
    s := 0.0;
    FOR j := 0 TO HISTORY_LEN - 1 DO
        s := s + of_t[i, j] * history[j];
    END_FOR;
    x[i] := s;
END_FOR;
