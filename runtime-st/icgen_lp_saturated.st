    (*
     * icgen runtime LP kernel, the outer controller: sat(K_s x) over its invariant set
     * Omega_s (Proc. 2.4), runtime-c/icgen_lp_saturated.c in Structured Text. Put by
     * the generator in place of the comment line "icgen: the outer controller" of
     * runtime-st/icgen_lp.st, whose header explains the interface. Reads
     *   gain_ks[NU, NX]          the outer gain K_s (normalised)
     *   u_lower[NU], u_upper[NU] the box U, the saturation bounds
     * and the work variables lo, hi : REAL_T. Closed form: it cannot fail. Its part
     * c sat(K_s r' / c) is clamp(K_s r', c u_lower, c u_upper).
     *)
    IF run_outer THEN
        FOR i := 0 TO NU - 1 DO
            s := 0.0;
            FOR j := 0 TO NX - 1 DO
                s := s + gain_ks[i, j] * ro[j];
            END_FOR;
            IF outer_part THEN
                lo := coefficient * u_lower[i];
                hi := coefficient * u_upper[i];
                IF s < lo THEN
                    s := lo;
                ELSIF s > hi THEN
                    s := hi;
                END_IF;
            END_IF;
            uo[i] := s;
        END_FOR;
        outer_ok := TRUE;
    END_IF;
