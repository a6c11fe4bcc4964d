    (*
     * icgen runtime LP kernel, the outer controller: vertex control over C_N
     * (Sect. 3.4) in its LP form (3.46) over the stored vertices, by the primal simplex
     * method over bases of NX vertices: runtime-c/icgen_lp_vertex.c in Structured Text,
     * step by step, with the same operations in the same order (see that file for the
     * LP, the method and every rule). Put by the generator in place of the comment
     * line "icgen: the outer controller" of runtime-st/icgen_lp.st, whose header
     * explains the interface, or of runtime-st/icgen_lp_vertex_law.st (the implicit
     * vertex control law, whose vertex_pivots is a VAR it copies to its output
     * pivots); the one call of icgen_vx_control that a pass makes.
     * Vertex control is positively homogeneous: its part at z = (r', c) is its value at
     * r', so outer_part makes no difference here.
     *
     * The function block provides, besides the LP kernel's names:
     *   VAR_OUTPUT vertex_pivots : DINT   the pivots of vertex control's LP this call
     *   VAR        vertex_basis : ARRAY[0..NX - 1] OF DINT, initialised to
     *              vx_cold_basis: the workspace's basis, reset by cold_start
     *   VAR CONSTANT
     *     VX_OPTIMAL (0), VX_BAD_START (1), VX_FAILED (2) : DINT
     *     VX_N, VX_ITERATION_CAP, VX_DEGENERATE_RUN : DINT
     *     VX_TOL_PRIMAL, VX_TOL_DUAL, VX_TOL_PIVOT, VX_TOL_SINGULAR : REAL_T
     *     vx_v[VX_N, NX] (the vertices), vx_u[VX_N, NU] (their control values),
     *     vx_cold_basis[NX] (a facet of C_N)
     *   VAR (work variables)
     *     vattempt, vit, vmade, vdegenerate, vleave, venter, vresult : DINT
     *     best_t, best_a, va, slack, beta : REAL_T
     *     vbland, vfinished, in_basis : BOOL
     *     vwork[NX], vperm[NX] : DINT;  vm[NX, NX], vy[NX], vlam[NX], vd[NX], vw[NX] : REAL_T
     * (and the LP kernel's i, j, k, p, swap, s, v, l, t, best, worst, singular, better).
     *
     * The counter is reset, and cold_start applied to the vertex basis, on pass 1,
     * before anything of this call reads them (the LP does not).
     *)
    IF pass = 1 THEN
        vertex_pivots := 0;
        IF cold_start THEN
            FOR k := 0 TO NX - 1 DO
                vertex_basis[k] := vx_cold_basis[k];
            END_FOR;
        END_IF;
    END_IF;
    IF run_outer THEN
        (* From the workspace's basis (outer_warm) or the cold basis, with one cold
           restart after a bad warm start. *)
        FOR k := 0 TO NX - 1 DO
            IF outer_warm THEN
                vwork[k] := vertex_basis[k];
            ELSE
                vwork[k] := vx_cold_basis[k];
            END_IF;
        END_FOR;
        FOR vattempt := 1 TO 2 DO
            (* One run of the primal simplex method at ro from vwork. *)
            vmade := 0;
            vdegenerate := 0;
            vbland := FALSE;
            vresult := VX_FAILED;
            vfinished := FALSE;
            FOR k := 0 TO NX - 1 DO
                IF vwork[k] < 0 OR vwork[k] >= VX_N THEN
                    vresult := VX_BAD_START;
                    vfinished := TRUE;
                END_IF;
            END_FOR;
            FOR vit := 0 TO VX_ITERATION_CAP DO
                IF NOT vfinished THEN
                    vleave := NX;
                    venter := VX_N;
                    worst := -VX_TOL_DUAL;
                    best_t := 0.0;
                    best_a := 0.0;
                    (* P M = L U of the matrix whose rows are the basis vertices. *)
                    FOR k := 0 TO NX - 1 DO
                        FOR j := 0 TO NX - 1 DO
                            vm[k, j] := vx_v[vwork[k], j];
                        END_FOR;
                        vperm[k] := k;
                    END_FOR;
                    singular := FALSE;
                    FOR j := 0 TO NX - 1 DO
                        IF NOT singular THEN
                            p := j;
                            IF vm[j, j] < 0.0 THEN
                                best := -vm[j, j];
                            ELSE
                                best := vm[j, j];
                            END_IF;
                            FOR i := j + 1 TO NX - 1 DO
                                IF vm[i, j] < 0.0 THEN
                                    v := -vm[i, j];
                                ELSE
                                    v := vm[i, j];
                                END_IF;
                                IF v > best THEN
                                    best := v;
                                    p := i;
                                END_IF;
                            END_FOR;
                            IF NOT (best >= VX_TOL_SINGULAR) THEN
                                singular := TRUE;
                            ELSE
                                IF p <> j THEN
                                    swap := vperm[j];
                                    FOR k := 0 TO NX - 1 DO
                                        v := vm[j, k];
                                        vm[j, k] := vm[p, k];
                                        vm[p, k] := v;
                                    END_FOR;
                                    vperm[j] := vperm[p];
                                    vperm[p] := swap;
                                END_IF;
                                FOR i := j + 1 TO NX - 1 DO
                                    l := vm[i, j] / vm[j, j];
                                    vm[i, j] := l;
                                    FOR k := j + 1 TO NX - 1 DO
                                        vm[i, k] := vm[i, k] - l * vm[j, k];
                                    END_FOR;
                                END_FOR;
                            END_IF;
                        END_IF;
                    END_FOR;
                    IF singular THEN
                        IF vmade = 0 THEN
                            vresult := VX_BAD_START;
                        ELSE
                            vresult := VX_FAILED;
                        END_IF;
                        vfinished := TRUE;
                    END_IF;
                END_IF;
                IF NOT vfinished THEN
                    (* The point y: M y = 1 (L w = P 1, U y = w). *)
                    FOR i := 0 TO NX - 1 DO
                        vy[i] := 1.0;
                    END_FOR;
                    FOR i := 0 TO NX - 1 DO
                        s := vy[i];
                        FOR k := 0 TO NX - 1 DO
                            IF k < i THEN
                                s := s - vm[i, k] * vy[k];
                            END_IF;
                        END_FOR;
                        vy[i] := s;
                    END_FOR;
                    FOR i := NX - 1 TO 0 BY -1 DO
                        s := vy[i];
                        FOR k := i + 1 TO NX - 1 DO
                            s := s - vm[i, k] * vy[k];
                        END_FOR;
                        vy[i] := s / vm[i, i];
                    END_FOR;
                    IF vmade = 0 THEN
                        (* The start must be a point of the polar set. *)
                        FOR j := 0 TO VX_N - 1 DO
                            s := 0.0;
                            FOR k := 0 TO NX - 1 DO
                                s := s + vx_v[j, k] * vy[k];
                            END_FOR;
                            IF NOT (s - 1.0 <= VX_TOL_PRIMAL) THEN
                                vresult := VX_BAD_START;
                                vfinished := TRUE;
                                EXIT;
                            END_IF;
                        END_FOR;
                    END_IF;
                END_IF;
                IF NOT vfinished THEN
                    (* The multipliers: M^T lambda = r (U^T w = r, L^T w' = w,
                       lambda = P^T w'). *)
                    FOR i := 0 TO NX - 1 DO
                        s := ro[i];
                        FOR k := 0 TO NX - 1 DO
                            IF k < i THEN
                                s := s - vm[k, i] * vw[k];
                            END_IF;
                        END_FOR;
                        vw[i] := s / vm[i, i];
                    END_FOR;
                    FOR i := NX - 1 TO 0 BY -1 DO
                        s := vw[i];
                        FOR k := i + 1 TO NX - 1 DO
                            s := s - vm[k, i] * vw[k];
                        END_FOR;
                        vw[i] := s;
                    END_FOR;
                    FOR i := 0 TO NX - 1 DO
                        vlam[vperm[i]] := vw[i];
                    END_FOR;
                    (* The leaving vertex: the most negative multiplier (Bland: the
                       smallest vertex index). *)
                    FOR k := 0 TO NX - 1 DO
                        IF vbland THEN
                            IF vlam[k] < -VX_TOL_DUAL THEN
                                IF vleave = NX THEN
                                    vleave := k;
                                ELSIF vwork[k] < vwork[vleave] THEN
                                    vleave := k;
                                END_IF;
                            END_IF;
                        ELSIF vlam[k] < worst THEN
                            worst := vlam[k];
                            vleave := k;
                        END_IF;
                    END_FOR;
                    IF vleave = NX THEN
                        (* Optimal: u = sum max(lambda_k, 0) u_{B_k}. *)
                        FOR i := 0 TO NU - 1 DO
                            s := 0.0;
                            FOR k := 0 TO NX - 1 DO
                                IF vlam[k] < 0.0 THEN
                                    beta := 0.0;
                                ELSE
                                    beta := vlam[k];
                                END_IF;
                                s := s + beta * vx_u[vwork[k], i];
                            END_FOR;
                            uo[i] := s;
                        END_FOR;
                        vresult := VX_OPTIMAL;
                        vfinished := TRUE;
                    ELSIF vit = VX_ITERATION_CAP THEN
                        vresult := VX_FAILED;
                        vfinished := TRUE;
                    END_IF;
                END_IF;
                IF NOT vfinished THEN
                    (* The direction: M d = -e_leave. *)
                    FOR i := 0 TO NX - 1 DO
                        IF vperm[i] = vleave THEN
                            vd[i] := -1.0;
                        ELSE
                            vd[i] := 0.0;
                        END_IF;
                    END_FOR;
                    FOR i := 0 TO NX - 1 DO
                        s := vd[i];
                        FOR k := 0 TO NX - 1 DO
                            IF k < i THEN
                                s := s - vm[i, k] * vd[k];
                            END_IF;
                        END_FOR;
                        vd[i] := s;
                    END_FOR;
                    FOR i := NX - 1 TO 0 BY -1 DO
                        s := vd[i];
                        FOR k := i + 1 TO NX - 1 DO
                            s := s - vm[i, k] * vd[k];
                        END_FOR;
                        vd[i] := s / vm[i, i];
                    END_FOR;
                    (* The entering vertex: the ratio test over the vertices outside the
                       basis with a_j = v_j.d > VX_TOL_PIVOT, the least
                       max(0, 1 - v_j.y) / a_j, ties to the larger a_j (Bland: the
                       smaller index). *)
                    FOR j := 0 TO VX_N - 1 DO
                        in_basis := FALSE;
                        FOR k := 0 TO NX - 1 DO
                            IF vwork[k] = j THEN
                                in_basis := TRUE;
                            END_IF;
                        END_FOR;
                        IF NOT in_basis THEN
                            va := 0.0;
                            FOR k := 0 TO NX - 1 DO
                                va := va + vx_v[j, k] * vd[k];
                            END_FOR;
                            IF va > VX_TOL_PIVOT THEN
                                s := 0.0;
                                FOR k := 0 TO NX - 1 DO
                                    s := s + vx_v[j, k] * vy[k];
                                END_FOR;
                                slack := 1.0 - s;
                                IF slack < 0.0 THEN
                                    slack := 0.0;
                                END_IF;
                                t := slack / va;
                                IF venter = VX_N THEN
                                    better := TRUE;
                                ELSE
                                    better := t < best_t OR (NOT vbland AND t = best_t AND va > best_a);
                                END_IF;
                                IF better THEN
                                    venter := j;
                                    best_t := t;
                                    best_a := va;
                                END_IF;
                            END_IF;
                        END_IF;
                    END_FOR;
                    IF venter = VX_N THEN
                        vresult := VX_FAILED;
                        vfinished := TRUE;
                    ELSE
                        IF best_t <= 0.0 THEN
                            vdegenerate := vdegenerate + 1;
                            IF vdegenerate >= VX_DEGENERATE_RUN THEN
                                vbland := TRUE;
                            END_IF;
                        ELSE
                            vdegenerate := 0;
                        END_IF;
                        vwork[vleave] := venter;
                        vmade := vmade + 1;
                    END_IF;
                END_IF;
            END_FOR;
            IF vresult = VX_BAD_START AND outer_warm AND vattempt = 1 THEN
                FOR k := 0 TO NX - 1 DO
                    vwork[k] := vx_cold_basis[k];
                END_FOR;
            ELSE
                EXIT;
            END_IF;
        END_FOR;
        vertex_pivots := vertex_pivots + vmade;
        IF outer_warm THEN
            (* The workspace gets the optimal basis, or the cold basis after a
               failure. *)
            FOR k := 0 TO NX - 1 DO
                IF vresult = VX_OPTIMAL THEN
                    vertex_basis[k] := vwork[k];
                ELSE
                    vertex_basis[k] := vx_cold_basis[k];
                END_IF;
            END_FOR;
        END_IF;
        outer_ok := vresult = VX_OPTIMAL;
    END_IF;
