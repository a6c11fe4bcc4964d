        (* icgen runtime LP kernel, the inner controller: the gain K, ui = K ri (the C's
           runtime-c/icgen_lp_inner_gain.c, the same operations in the same order). Put
           by the generator in place of each comment line "icgen: the inner controller"
           of runtime-st/icgen_lp.st, whose header explains the interface. Linear: it
           cannot fail. *)
        FOR i := 0 TO NU - 1 DO
            s := 0.0;
            FOR j := 0 TO NX - 1 DO
                s := s + gain_k[i, j] * ri[j];
            END_FOR;
            ui[i] := s;
        END_FOR;
        inner_ok := TRUE;
