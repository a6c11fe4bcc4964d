(*
 * icgen runtime QP kernel, IEC 61131-3 Structured Text: implicit MPC (the condensed QP
 * (3.20)) and implicit interpolating control via QP ((4.65)/(4.66) and their saturated
 * and robust forms), solved online by a dense dual active-set method. The statements
 * of the function block body: no recursion, no pointers, no dynamic memory, no library
 * calls; every FOR loop ends at a constant.
 *
 * Written once by hand and copied verbatim into every emitted <prefix>.st of an
 * implicit QP law. It is runtime-c/icgen_qp.c step by step, with the same operations
 * in the same order (see that file for the QP, the method of Goldfarb and Idnani, every
 * rule, the fallbacks and the status codes), so that the ST and the C give the same
 * bits: the same Givens rotations (and the same square root without a library), the
 * same recomputation of the point and the multipliers after every added row, the same
 * entering and leaving rows, the same cap, the same cold retry and fallbacks. Three
 * differences, none of which changes a decision or a number:
 *   - the workspace (the warm-start working set, the MPC fallback sequence and the
 *     solver's scratch) is the function block's own variables, kept in the instance
 *     between calls; the input cold_start = TRUE resets it first (the C's
 *     <prefix>_workspace_init); there is no null workspace (cold_start on every call
 *     is the C's null workspace);
 *   - ST has no functions inside a function block, so one solve is one bounded loop of
 *     events, each doing in this order: (1) pick its row (a row of the warm working set;
 *     or the scan for the most violated row; or the row being added), (2) the direction
 *     d = J'a of that row, (3) the step logic, (4) the update of the factors (add a row
 *     or drop one, with the Givens rotations), (5) the recomputation of the point and
 *     the multipliers, (6) the dual feasibility test of the initial working set. The C
 *     calls the same operations in the same sequence: the warm rows one per event, then
 *     "refresh, drop the most negative multiplier" (its drop done at the next event's
 *     stage 4), then per working-set change "direction, step, add and refresh, or drop";
 *   - the C's points passed by pointer (the optimum, the MPC candidate, a controller
 *     alone) are copied into zi, and the MPC candidate is shifted in place after the
 *     optimum is copied into it (every copy is exact, and the C's shift reads every
 *     entry before writing it).
 *
 * The function block provides (REAL_T is LREAL: implicit laws are emitted in double):
 *   VAR_INPUT  x : ARRAY[0..NX - 1] OF REAL_T (or, for an input-output plant, a VAR
 *              computed from the history); cold_start : BOOL
 *   VAR_OUTPUT u : ARRAY[0..NU - 1] OF REAL_T; status : INT;
 *              iterations : DINT (the working-set changes of this call)
 *   VAR (the workspace, kept between calls)
 *              active : ARRAY[0..NZ - 1] OF DINT; n_active : DINT;
 *              candidate : ARRAY[0..NZ - 1] OF REAL_T; candidate_valid : BOOL
 *   VAR (the solver's scratch; nothing in it is read before this call writes it)
 *              jm, rm : ARRAY[0..NZ - 1, 0..NZ - 1] OF REAL_T (the C's j and r);
 *              z, lambda, f : ARRAY[0..NZ - 1] OF REAL_T; w : ARRAY[0..N_ROWS - 1] OF
 *              REAL_T; in_set : ARRAY[0..N_ROWS - 1] OF BOOL; act : ARRAY[0..NZ - 1]
 *              OF DINT; q : DINT
 *   VAR CONSTANT
 *     STATUS_IN_DOMAIN (0), STATUS_OUT_OF_DOMAIN (1), STATUS_NOT_FINITE (2),
 *     STATUS_SOLVER_FALLBACK (3), STATUS_SOLVER_FALLBACK_INPUT_ONLY (4) : INT
 *     QP_OPTIMAL (0), QP_INFEASIBLE (1), QP_FAILED (2) : DINT
 *     PHASE_WARM, PHASE_DUAL, PHASE_SCAN, PHASE_STEP; UPD_NONE, UPD_ADD, UPD_REMOVE;
 *     OUT_SAFE, OUT_POINT, OUT_SIMPLE : DINT
 *     NX, NU, NZ, N_ROWS, N_DOMAIN, N_U_ROWS, ITERATION_CAP, N_CONTROLLERS : DINT
 *     TOL_PRIMAL, ZERO_PIVOT, C_ZERO, TWO_64, TWO_M64, TWO_32, TWO_M32 : REAL_T
 *     HAS_LINEAR, IS_MPC, OUT_OF_DOMAIN_SAFE : BOOL
 *     qp_a[N_ROWS, NZ], qp_b0[N_ROWS], qp_e[N_ROWS, NX], qp_f[NZ, NX], qp_j0[NZ, NZ],
 *     domain_a[N_DOMAIN, NX], domain_b[N_DOMAIN], box_lower[NX], box_upper[NX],
 *     x_unit_inv[NX], u_unit[NU], gain_k[NU, NX], tail_x[NU, NX], tail_z[NU, NZ],
 *     gains[N_CONTROLLERS, NU, NX], saturated[N_CONTROLLERS] (1 or 0), u_lower[NU],
 *     u_upper[NU] (a polytopic U: its bounding box), u_rows[N_U_ROWS, NU],
 *     u_rhs[N_U_ROWS] (a polytopic U's rows, normalised, unit norm; one unused entry
 *     for a box U), safe_input[NU]
 *   VAR (work variables)
 *     i, j, k, col, ctl, attempt, ev, gi, g, phase, upd, out_mode, wi, kd, scans,
 *     changes, made, solve_made, run_result, n_warm, row, p, pos, rm_pos, pending_pos,
 *     worst, add_row, r0, lam_at : DINT
 *     s, v, all_sq, free_sq, viol, d2, t, t1, ti, li, lambda_p, add_lambda, most, best,
 *     ax, ay, gm, gxs, gys, gh, gc, gs, gr, gx, gy, tx, ty, sv, sc, sy, sq, r1, lam,
 *     kr, lo, hi : REAL_T
 *     not_finite, outside, spanned, full, finished, do_dir, do_refresh, pending,
 *     found, have, feasible, shift : BOOL
 *     xs[NX], zi[NZ], d[NZ], rate[NZ] (the C's step), yv[NZ], jtf[NZ], tail[NU] : REAL_T
 *
 * Non-finite test: v - v is 0 for every finite v, NaN for NaN and both infinities.
 * AND and OR evaluate both operands in IEC 61131-3: no condition below relies on
 * short-circuit evaluation (an index that is valid only when another condition holds
 * is read inside an IF on that condition). The divisors are the diagonal of R (not 0:
 * a row joins the working set only when the set does not span it), the positive rate
 * of a leaving row, the positive norm d2 of an unspanned direction, and in the rotation
 * and the square root positive numbers (or NaN, which a failed solve then reports).
 *)
iterations := 0;
IF cold_start THEN
    n_active := 0;
    candidate_valid := FALSE;
END_IF;
not_finite := FALSE;
FOR i := 0 TO NX - 1 DO
    IF NOT ((x[i] - x[i]) = 0.0) THEN
        not_finite := TRUE;
    END_IF;
END_FOR;
out_mode := OUT_SAFE;
shift := FALSE;

IF not_finite THEN
    status := STATUS_NOT_FINITE;
ELSE
    FOR i := 0 TO NX - 1 DO
        xs[i] := x[i] * x_unit_inv[i];
    END_FOR;
    (* The box first, so that the rows below only meet bounded states. *)
    outside := FALSE;
    FOR i := 0 TO NX - 1 DO
        IF NOT (xs[i] >= box_lower[i] AND xs[i] <= box_upper[i]) THEN
            outside := TRUE;
        END_IF;
    END_FOR;
    IF NOT outside THEN
        FOR k := 0 TO N_DOMAIN - 1 DO
            s := 0.0;
            FOR j := 0 TO NX - 1 DO
                s := s + domain_a[k, j] * xs[j];
            END_FOR;
            IF NOT (s <= domain_b[k]) THEN
                outside := TRUE;
                EXIT;
            END_IF;
        END_FOR;
    END_IF;

    IF outside THEN
        status := STATUS_OUT_OF_DOMAIN;
        IF OUT_OF_DOMAIN_SAFE THEN
            out_mode := OUT_SAFE;
        ELSE
            out_mode := OUT_SIMPLE;
        END_IF;
    ELSE
        (* This call's right-hand sides w = b0 + e.x~ and linear term f = F x~. *)
        FOR k := 0 TO N_ROWS - 1 DO
            s := 0.0;
            FOR j := 0 TO NX - 1 DO
                s := s + qp_e[k, j] * xs[j];
            END_FOR;
            w[k] := qp_b0[k] + s;
        END_FOR;
        FOR i := 0 TO NZ - 1 DO
            IF HAS_LINEAR THEN
                s := 0.0;
                FOR j := 0 TO NX - 1 DO
                    s := s + qp_f[i, j] * xs[j];
                END_FOR;
                f[i] := s;
            ELSE
                f[i] := 0.0;
            END_IF;
        END_FOR;

        (* The solve from the warm working set active[0 .. n_active - 1], and once more
           from the cold start when that failed with a non-empty warm set. *)
        made := 0;
        FOR attempt := 1 TO 2 DO
            IF attempt = 1 THEN
                n_warm := n_active;
            ELSE
                n_warm := 0;
            END_IF;
            (* J = J0 + 0 and R = 0 * J0 (as the C, signs of zeros included), and no row
               in the working set (a NaN right-hand side counts as in it). *)
            FOR i := 0 TO NZ - 1 DO
                FOR k := 0 TO NZ - 1 DO
                    jm[i, k] := qp_j0[i, k] + 0.0;
                    rm[i, k] := qp_j0[i, k] * 0.0;
                END_FOR;
            END_FOR;
            FOR k := 0 TO N_ROWS - 1 DO
                in_set[k] := NOT (w[k] = w[k]);
            END_FOR;
            q := 0;
            changes := 0;
            solve_made := 0;
            phase := PHASE_WARM;
            wi := 0;
            kd := 0;
            scans := 0;
            pending := FALSE;
            run_result := QP_FAILED;
            finished := FALSE;
            (* At most NZ + 1 events add the warm rows, NZ more drop rows for dual
               feasibility, and ITERATION_CAP + 1 make working-set changes. *)
            FOR ev := 0 TO 2 * NZ + ITERATION_CAP + 3 DO
                do_dir := FALSE;
                do_refresh := FALSE;
                upd := UPD_NONE;
                (* 1. The row of this event. *)
                IF phase = PHASE_WARM THEN
                    IF wi < n_warm AND wi < NZ THEN
                        row := active[wi];
                        wi := wi + 1;
                        IF row >= 0 AND row < N_ROWS THEN
                            IF NOT in_set[row] THEN
                                do_dir := TRUE;
                            END_IF;
                        END_IF;
                    ELSE
                        phase := PHASE_DUAL;
                    END_IF;
                ELSIF phase = PHASE_SCAN THEN
                    IF scans > ITERATION_CAP THEN
                        solve_made := changes;
                        run_result := QP_FAILED;
                        finished := TRUE;
                    ELSE
                        (* The most violated row (the first on ties). *)
                        best := TOL_PRIMAL;
                        p := N_ROWS;
                        FOR k := 0 TO N_ROWS - 1 DO
                            IF NOT in_set[k] THEN
                                s := 0.0;
                                FOR j := 0 TO NZ - 1 DO
                                    s := s + qp_a[k, j] * z[j];
                                END_FOR;
                                v := s - w[k];
                                IF v > best THEN
                                    best := v;
                                    p := k;
                                END_IF;
                            END_IF;
                        END_FOR;
                        IF p = N_ROWS THEN
                            (* A NaN point violates no row: only a finite one is an
                               optimum. *)
                            run_result := QP_OPTIMAL;
                            FOR i := 0 TO NZ - 1 DO
                                IF NOT ((z[i] - z[i]) = 0.0) THEN
                                    run_result := QP_FAILED;
                                END_IF;
                            END_FOR;
                            solve_made := changes;
                            finished := TRUE;
                        ELSE
                            lambda_p := 0.0;
                            phase := PHASE_STEP;
                            row := p;
                            do_dir := TRUE;
                        END_IF;
                    END_IF;
                ELSIF phase = PHASE_STEP THEN
                    row := p;
                    do_dir := TRUE;
                END_IF;

                (* 2. d = J'a_row; the working set spans the row when
                   |d_{q..}| <= ZERO_PIVOT |d|. *)
                IF do_dir THEN
                    all_sq := 0.0;
                    free_sq := 0.0;
                    FOR col := 0 TO NZ - 1 DO
                        v := 0.0;
                        FOR i := 0 TO NZ - 1 DO
                            v := v + jm[i, col] * qp_a[row, i];
                        END_FOR;
                        d[col] := v;
                        all_sq := all_sq + v * v;
                        IF col >= q THEN
                            free_sq := free_sq + v * v;
                        END_IF;
                    END_FOR;
                    spanned := free_sq <= ZERO_PIVOT * ZERO_PIVOT * all_sq;
                END_IF;

                (* 3. What changes in the working set. *)
                IF phase = PHASE_WARM AND do_dir THEN
                    IF NOT spanned THEN
                        upd := UPD_ADD;
                        add_row := row;
                        add_lambda := 0.0;
                    END_IF;
                ELSIF phase = PHASE_STEP THEN
                    (* Raise p's multiplier until p holds, dropping rows on the way. *)
                    changes := changes + 1;
                    IF changes > ITERATION_CAP THEN
                        solve_made := changes - 1;
                        run_result := QP_FAILED;
                        finished := TRUE;
                    ELSE
                        (* rate = R^-1 d_1, the multipliers' rate of change. *)
                        FOR i := q - 1 TO 0 BY -1 DO
                            v := d[i];
                            FOR k := i + 1 TO NZ - 1 DO
                                IF k >= q THEN
                                    EXIT;
                                END_IF;
                                v := v - rm[i, k] * rate[k];
                            END_FOR;
                            rate[i] := v / rm[i, i];
                        END_FOR;
                        s := 0.0;
                        FOR j := 0 TO NZ - 1 DO
                            s := s + qp_a[p, j] * z[j];
                        END_FOR;
                        viol := s - w[p];
                        d2 := 0.0;
                        FOR i := q TO NZ - 1 DO
                            d2 := d2 + d[i] * d[i];
                        END_FOR;
                        (* The leaving row: the first multiplier to reach zero. *)
                        pos := NZ;
                        t1 := 0.0;
                        FOR i := 0 TO NZ - 1 DO
                            IF i >= q THEN
                                EXIT;
                            END_IF;
                            IF rate[i] > ZERO_PIVOT THEN
                                IF lambda[i] > 0.0 THEN
                                    li := lambda[i];
                                ELSE
                                    li := 0.0;
                                END_IF;
                                ti := li / rate[i];
                                IF pos = NZ OR ti < t1 THEN
                                    t1 := ti;
                                    pos := i;
                                END_IF;
                            END_IF;
                        END_FOR;
                        full := FALSE;
                        IF spanned THEN
                            IF pos = NZ THEN
                                (* A violated row spanned by the working set with no
                                   row to drop: the QP is infeasible. *)
                                solve_made := changes;
                                run_result := QP_INFEASIBLE;
                                finished := TRUE;
                            ELSE
                                t := t1;
                            END_IF;
                        ELSIF pos <> NZ AND t1 < viol / d2 THEN
                            t := t1;
                        ELSE
                            full := TRUE;
                            t := viol / d2;
                        END_IF;
                        IF NOT finished THEN
                            IF NOT spanned THEN
                                (* z -= t J_2 d_2. *)
                                FOR i := 0 TO NZ - 1 DO
                                    v := 0.0;
                                    FOR k := q TO NZ - 1 DO
                                        v := v + jm[i, k] * d[k];
                                    END_FOR;
                                    z[i] := z[i] - t * v;
                                END_FOR;
                            END_IF;
                            FOR i := 0 TO NZ - 1 DO
                                IF i >= q THEN
                                    EXIT;
                                END_IF;
                                lambda[i] := lambda[i] - t * rate[i];
                            END_FOR;
                            lambda_p := lambda_p + t;
                            IF full THEN
                                upd := UPD_ADD;
                                add_row := p;
                                add_lambda := lambda_p;
                                do_refresh := TRUE;
                                phase := PHASE_SCAN;
                                scans := scans + 1;
                            ELSE
                                upd := UPD_REMOVE;
                                rm_pos := pos;
                            END_IF;
                        END_IF;
                    END_IF;
                ELSIF phase = PHASE_DUAL AND pending THEN
                    (* The drop chosen by the previous event's dual feasibility test. *)
                    upd := UPD_REMOVE;
                    rm_pos := pending_pos;
                    pending := FALSE;
                END_IF;

                (* 4. The factors. Adding row add_row with d = J'a (not spanned):
                   rotations zero d below position q, the rest becomes R's new column.
                   Dropping the row at position rm_pos: R's columns shift left, then
                   rotations of rows g, g + 1 (and of J's columns) restore the
                   triangle. *)
                IF upd = UPD_REMOVE THEN
                    in_set[act[rm_pos]] := FALSE;
                    FOR col := rm_pos TO NZ - 1 DO
                        IF col + 1 >= q THEN
                            EXIT;
                        END_IF;
                        FOR i := 0 TO NZ - 1 DO
                            IF i >= q THEN
                                EXIT;
                            END_IF;
                            rm[i, col] := rm[i, col + 1];
                        END_FOR;
                        act[col] := act[col + 1];
                        lambda[col] := lambda[col + 1];
                    END_FOR;
                    FOR i := 0 TO NZ - 1 DO
                        IF i >= q THEN
                            EXIT;
                        END_IF;
                        rm[i, q - 1] := 0.0;
                    END_FOR;
                END_IF;
                IF upd <> UPD_NONE THEN
                    (* The rotations: adding, of d's entries (g, g + 1) for g from NZ - 2
                       down to q; dropping, of R's rows (g, g + 1) for g from rm_pos up
                       to q - 2; each also of J's columns g and g + 1. *)
                    FOR gi := 0 TO NZ - 2 DO
                        IF upd = UPD_ADD THEN
                            g := NZ - 2 - gi;
                            IF g < q THEN
                                EXIT;
                            END_IF;
                            gx := d[g];
                            gy := d[g + 1];
                        ELSE
                            g := rm_pos + gi;
                            IF g + 1 >= q THEN
                                EXIT;
                            END_IF;
                            gx := rm[g, g];
                            gy := rm[g + 1, g];
                        END_IF;
                        (* The Givens rotation (gc, gs) with gc gx + gs gy = gr,
                           -gs gx + gc gy = 0, scaled against overflow. *)
                        IF gx < 0.0 THEN
                            ax := -gx;
                        ELSE
                            ax := gx;
                        END_IF;
                        IF gy < 0.0 THEN
                            ay := -gy;
                        ELSE
                            ay := gy;
                        END_IF;
                        IF ax > ay THEN
                            gm := ax;
                        ELSE
                            gm := ay;
                        END_IF;
                        IF gy = 0.0 THEN
                            gc := 1.0;
                            gs := 0.0;
                            gr := gx;
                        ELSE
                            gxs := gx / gm;
                            gys := gy / gm;
                            (* sq = the square root of sv without a library: sv brought
                               into [1/4, 4) by exact powers of two, then six Newton
                               steps from (1 + sv) / 2 (the C's icgen_sqrt). *)
                            sv := gxs * gxs + gys * gys;
                            IF NOT (sv > 0.0) OR NOT ((sv - sv) = 0.0) THEN
                                IF sv = sv AND sv <= 0.0 THEN
                                    sq := 0.0;
                                ELSE
                                    sq := sv;
                                END_IF;
                            ELSE
                                sc := 1.0;
                                FOR k := 0 TO 16 DO
                                    IF NOT (sv >= TWO_64) THEN
                                        EXIT;
                                    END_IF;
                                    sv := sv * TWO_M64;
                                    sc := sc * TWO_32;
                                END_FOR;
                                FOR k := 0 TO 17 DO
                                    IF NOT (sv < TWO_M64) THEN
                                        EXIT;
                                    END_IF;
                                    sv := sv * TWO_64;
                                    sc := sc * TWO_M32;
                                END_FOR;
                                FOR k := 0 TO 32 DO
                                    IF NOT (sv >= 4.0) THEN
                                        EXIT;
                                    END_IF;
                                    sv := sv * 0.25;
                                    sc := sc * 2.0;
                                END_FOR;
                                FOR k := 0 TO 32 DO
                                    IF NOT (sv < 0.25) THEN
                                        EXIT;
                                    END_IF;
                                    sv := sv * 4.0;
                                    sc := sc * 0.5;
                                END_FOR;
                                sy := 0.5 * (1.0 + sv);
                                FOR k := 0 TO 5 DO
                                    sy := 0.5 * (sy + sv / sy);
                                END_FOR;
                                sq := sy * sc;
                            END_IF;
                            gh := gm * sq;
                            gc := gx / gh;
                            gs := gy / gh;
                            gr := gh;
                        END_IF;
                        IF gs <> 0.0 THEN
                            IF upd = UPD_ADD THEN
                                d[g] := gr;
                                d[g + 1] := 0.0;
                            ELSE
                                FOR col := g + 1 TO NZ - 1 DO
                                    IF col + 1 >= q THEN
                                        EXIT;
                                    END_IF;
                                    tx := rm[g, col];
                                    ty := rm[g + 1, col];
                                    rm[g, col] := gc * tx + gs * ty;
                                    rm[g + 1, col] := -gs * tx + gc * ty;
                                END_FOR;
                                rm[g, g] := gr;
                                rm[g + 1, g] := 0.0;
                            END_IF;
                            (* Columns g and g + 1 of J. *)
                            FOR i := 0 TO NZ - 1 DO
                                tx := jm[i, g];
                                ty := jm[i, g + 1];
                                jm[i, g] := gc * tx + gs * ty;
                                jm[i, g + 1] := -gs * tx + gc * ty;
                            END_FOR;
                        END_IF;
                    END_FOR;
                    IF upd = UPD_ADD THEN
                        FOR i := 0 TO NZ - 1 DO
                            IF i > q THEN
                                EXIT;
                            END_IF;
                            rm[i, q] := d[i];
                        END_FOR;
                        act[q] := add_row;
                        lambda[q] := add_lambda;
                        in_set[add_row] := TRUE;
                        q := q + 1;
                    ELSE
                        q := q - 1;
                    END_IF;
                END_IF;

                (* The dual feasibility of the initial working set: at most NZ + 1
                   times, recompute and drop the most negative multiplier. *)
                IF phase = PHASE_DUAL THEN
                    IF kd <= NZ THEN
                        do_refresh := TRUE;
                    ELSE
                        phase := PHASE_SCAN;
                    END_IF;
                END_IF;

                (* 5. The minimiser on the working set and its multipliers, from the
                   factors: z = J_1 R^-T c_A - J_2 J_2'f,
                   lambda = -R^-1 (R^-T c_A + J_1'f). *)
                IF do_refresh THEN
                    FOR i := 0 TO NZ - 1 DO
                        IF i >= q THEN
                            EXIT;
                        END_IF;
                        v := w[act[i]];
                        FOR k := 0 TO NZ - 1 DO
                            IF k >= i THEN
                                EXIT;
                            END_IF;
                            v := v - rm[k, i] * yv[k];
                        END_FOR;
                        yv[i] := v / rm[i, i];
                    END_FOR;
                    FOR k := 0 TO NZ - 1 DO
                        v := 0.0;
                        FOR i := 0 TO NZ - 1 DO
                            v := v + jm[i, k] * f[i];
                        END_FOR;
                        jtf[k] := v;
                    END_FOR;
                    FOR i := q TO NZ - 1 DO
                        yv[i] := -jtf[i];
                    END_FOR;
                    FOR i := 0 TO NZ - 1 DO
                        v := 0.0;
                        FOR k := 0 TO NZ - 1 DO
                            v := v + jm[i, k] * yv[k];
                        END_FOR;
                        z[i] := v;
                    END_FOR;
                    FOR i := q - 1 TO 0 BY -1 DO
                        v := -(yv[i] + jtf[i]);
                        FOR k := i + 1 TO NZ - 1 DO
                            IF k >= q THEN
                                EXIT;
                            END_IF;
                            v := v - rm[i, k] * lambda[k];
                        END_FOR;
                        lambda[i] := v / rm[i, i];
                    END_FOR;
                END_IF;

                (* 6. The most negative multiplier, dropped at the next event. *)
                IF phase = PHASE_DUAL THEN
                    worst := NZ;
                    most := 0.0;
                    FOR i := 0 TO NZ - 1 DO
                        IF i >= q THEN
                            EXIT;
                        END_IF;
                        IF lambda[i] < most THEN
                            most := lambda[i];
                            worst := i;
                        END_IF;
                    END_FOR;
                    IF worst = NZ THEN
                        phase := PHASE_SCAN;
                    ELSE
                        pending := TRUE;
                        pending_pos := worst;
                        kd := kd + 1;
                    END_IF;
                END_IF;
                IF finished THEN
                    EXIT;
                END_IF;
            END_FOR;
            IF NOT finished THEN
                (* Unreachable: the events above suffice for every solve. *)
                solve_made := changes;
                run_result := QP_FAILED;
            END_IF;
            made := made + solve_made;
            IF NOT (run_result = QP_FAILED AND n_active > 0) OR attempt = 2 THEN
                EXIT;
            END_IF;
        END_FOR;
        iterations := made;

        IF run_result = QP_OPTIMAL THEN
            FOR i := 0 TO NZ - 1 DO
                IF i < q THEN
                    active[i] := act[i];
                ELSE
                    active[i] := 0;
                END_IF;
                zi[i] := z[i];
            END_FOR;
            n_active := q;
            IF IS_MPC THEN
                FOR i := 0 TO NZ - 1 DO
                    candidate[i] := z[i];
                END_FOR;
                shift := TRUE;
                candidate_valid := TRUE;
            END_IF;
            out_mode := OUT_POINT;
            status := STATUS_IN_DOMAIN;
        ELSE
            n_active := 0;
            (* The fallback: a point checked feasible at this call's right-hand sides:
               MPC the kept shifted sequence; interpolation each controller alone, from
               the last to the first. *)
            found := FALSE;
            FOR ctl := N_CONTROLLERS - 1 TO 0 BY -1 DO
                IF IS_MPC THEN
                    have := candidate_valid;
                    FOR i := 0 TO NZ - 1 DO
                        zi[i] := candidate[i];
                    END_FOR;
                ELSE
                    (* Controller ctl alone: r_ctl = x~, lambda_ctl = 1, the rest 0 (z = 0
                       for the first controller). *)
                    have := TRUE;
                    r0 := (ctl - 1) * NX;
                    lam_at := (N_CONTROLLERS - 1) * NX + ctl - 1;
                    FOR i := 0 TO NZ - 1 DO
                        IF ctl > 0 AND i >= r0 AND i < r0 + NX THEN
                            zi[i] := xs[i - r0];
                        ELSIF ctl > 0 AND i = lam_at THEN
                            zi[i] := 1.0;
                        ELSE
                            zi[i] := 0.0;
                        END_IF;
                    END_FOR;
                END_IF;
                IF have THEN
                    feasible := TRUE;
                    FOR k := 0 TO N_ROWS - 1 DO
                        s := 0.0;
                        FOR j := 0 TO NZ - 1 DO
                            s := s + qp_a[k, j] * zi[j];
                        END_FOR;
                        IF NOT (s - w[k] <= TOL_PRIMAL) THEN
                            feasible := FALSE;
                            EXIT;
                        END_IF;
                    END_FOR;
                    IF feasible THEN
                        found := TRUE;
                        EXIT;
                    END_IF;
                END_IF;
            END_FOR;
            IF found THEN
                shift := IS_MPC;
                out_mode := OUT_POINT;
                status := STATUS_SOLVER_FALLBACK;
            ELSE
                IF IS_MPC THEN
                    candidate_valid := FALSE;
                END_IF;
                IF run_result = QP_INFEASIBLE THEN
                    status := STATUS_OUT_OF_DOMAIN;
                    IF OUT_OF_DOMAIN_SAFE THEN
                        out_mode := OUT_SAFE;
                    ELSE
                        out_mode := OUT_SIMPLE;
                    END_IF;
                ELSE
                    status := STATUS_SOLVER_FALLBACK_INPUT_ONLY;
                    out_mode := OUT_SIMPLE;
                END_IF;
            END_IF;
        END_IF;
        IF shift THEN
            (* MPC: the candidate becomes (z_1 .. z_{N-1}, K x_N), K x_N = tail_x x~ +
               tail_z z computed first. *)
            FOR i := 0 TO NU - 1 DO
                s := 0.0;
                FOR j := 0 TO NX - 1 DO
                    s := s + tail_x[i, j] * xs[j];
                END_FOR;
                v := 0.0;
                FOR j := 0 TO NZ - 1 DO
                    v := v + tail_z[i, j] * candidate[j];
                END_FOR;
                tail[i] := s + v;
            END_FOR;
            FOR i := 0 TO NZ - 1 DO
                IF i + NU >= NZ THEN
                    EXIT;
                END_IF;
                candidate[i] := candidate[i + NU] + 0.0;
            END_FOR;
            FOR i := 0 TO NU - 1 DO
                candidate[NZ - NU + i] := tail[i];
            END_FOR;
        END_IF;
    END_IF;
END_IF;

(* The output. The input of status 4 (and, with the clamp policy, outside the domain):
   MPC the terminal gain K x~; interpolation the last controller alone. *)
IF out_mode = OUT_SIMPLE AND NOT IS_MPC THEN
    ctl := N_CONTROLLERS - 1;
    r0 := (ctl - 1) * NX;
    lam_at := (N_CONTROLLERS - 1) * NX + ctl - 1;
    FOR i := 0 TO NZ - 1 DO
        IF ctl > 0 AND i >= r0 AND i < r0 + NX THEN
            zi[i] := xs[i - r0];
        ELSIF ctl > 0 AND i = lam_at THEN
            zi[i] := 1.0;
        ELSE
            zi[i] := 0.0;
        END_IF;
    END_FOR;
    out_mode := OUT_POINT;
END_IF;
IF out_mode = OUT_SIMPLE THEN
    FOR i := 0 TO NU - 1 DO
        s := 0.0;
        FOR j := 0 TO NX - 1 DO
            s := s + gain_k[i, j] * xs[j];
        END_FOR;
        u[i] := s;
    END_FOR;
ELSIF out_mode = OUT_POINT THEN
    (* The input of the point zi: MPC u~ = z_0; interpolation
       u~ = K_1 (x~ - sum r_i) + sum u_i, u_i = K_i r_i, or for a saturated controller
       clamp(K_i r_i, lambda_i u_lower, lambda_i u_upper), 0 when
       lambda_i <= C_ZERO. *)
    FOR i := 0 TO NU - 1 DO
        IF IS_MPC THEN
            u[i] := zi[i] + 0.0;
        ELSE
            v := 0.0;
            FOR j := 0 TO NX - 1 DO
                r1 := xs[j];
                FOR ctl := 1 TO N_CONTROLLERS - 1 DO
                    r1 := r1 - zi[(ctl - 1) * NX + j];
                END_FOR;
                v := v + gains[0, i, j] * r1;
            END_FOR;
            FOR ctl := 1 TO N_CONTROLLERS - 1 DO
                lam := zi[(N_CONTROLLERS - 1) * NX + ctl - 1];
                kr := 0.0;
                FOR j := 0 TO NX - 1 DO
                    kr := kr + gains[ctl, i, j] * zi[(ctl - 1) * NX + j];
                END_FOR;
                IF saturated[ctl] = 0 THEN
                    v := v + kr;
                ELSIF lam > C_ZERO THEN
                    lo := lam * u_lower[i];
                    hi := lam * u_upper[i];
                    IF kr < lo THEN
                        v := v + lo;
                    ELSIF kr > hi THEN
                        v := v + hi;
                    ELSE
                        v := v + kr;
                    END_IF;
                END_IF;
            END_FOR;
            u[i] := v;
        END_IF;
    END_FOR;
END_IF;
IF out_mode = OUT_SAFE THEN
    FOR i := 0 TO NU - 1 DO
        u[i] := safe_input[i];
    END_FOR;
ELSE
    (* Into the box U (a polytopic U: its bounding box, then scaled radially into U, the
       C's icgen_qp_output), then into the user's units. *)
    FOR i := 0 TO NU - 1 DO
        IF u[i] < u_lower[i] THEN
            u[i] := u_lower[i];
        ELSIF u[i] > u_upper[i] THEN
            u[i] := u_upper[i];
        END_IF;
    END_FOR;
    t := 1.0;
    FOR k := 0 TO N_U_ROWS - 1 DO
        s := 0.0;
        FOR i := 0 TO NU - 1 DO
            s := s + u_rows[k, i] * u[i];
        END_FOR;
        IF s > u_rhs[k] THEN
            v := u_rhs[k] / s;
            IF v < t THEN
                t := v;
            END_IF;
        END_IF;
    END_FOR;
    FOR i := 0 TO NU - 1 DO
        IF t < 1.0 THEN
            u[i] := u[i] * t;
        END_IF;
        u[i] := u[i] * u_unit[i];
    END_FOR;
END_IF;
