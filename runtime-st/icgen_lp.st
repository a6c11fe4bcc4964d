(*
 * icgen runtime LP kernel, IEC 61131-3 Structured Text: implicit interpolating control
 * via LP (4.10), solved online by a dense dual simplex method, with a saturated outer
 * controller (runtime-st/icgen_lp_saturated.st) or vertex control over C_N in its LP
 * form (3.46) (runtime-st/icgen_lp_vertex.st), whichever piece the generator puts in
 * place of the comment line "icgen: the outer controller" below. The statements of the
 * function block body: no recursion, no pointers, no dynamic memory, no library calls;
 * every FOR loop ends at a constant.
 *
 * Written once by hand and copied verbatim into every emitted <prefix>.st of an
 * implicit LP law. It is runtime-c/icgen_lp.c step by step, with the same operations
 * in the same order (see that file for the LP, the method and every rule), so that
 * the ST and the C give the same bits. Three differences, none of which changes a
 * decision or a number:
 *   - every row scan is a full scan (the C may skip rows that provably cannot be
 *     violated, which picks the same row);
 *   - the workspace (the warm-start basis) is the function block's own variable
 *     basis, kept in the instance between calls; the input cold_start = TRUE resets
 *     it to cold_basis first (the C's <prefix>_workspace_init);
 *   - ST has no functions inside a function block, so the C's calls of the outer
 *     controller (icgen_outer_part at r', then icgen_outer_input at x~ if that fails;
 *     or icgen_outer_input alone) are the passes of one loop over its piece, in the
 *     C's order, after the LP; the output is formed after it.
 *
 * The function block provides (REAL_T is LREAL: implicit laws are emitted in double):
 *   VAR_INPUT  x : ARRAY[0..NX - 1] OF REAL_T (or, for an input-output plant, a VAR
 *              computed from the history); cold_start : BOOL
 *   VAR_OUTPUT u : ARRAY[0..NU - 1] OF REAL_T; c : REAL_T; status : INT;
 *              pivots : DINT (the pivots of this call)
 *   VAR        basis : ARRAY[0..NZ - 1] OF DINT, initialised to cold_basis
 *   VAR CONSTANT
 *     STATUS_IN_DOMAIN (0), STATUS_OUT_OF_DOMAIN (1), STATUS_NOT_FINITE (2),
 *     STATUS_SOLVER_FALLBACK (3) : INT
 *     LP_OPTIMAL (0), LP_BAD_START (1), LP_FAILED (2) : DINT
 *     NX, NU, NZ (= NX + 1), N_ROWS, N_PARAM, N_DOMAIN, N_U_ROWS (0 for a box U),
 *     ITERATION_CAP, DEGENERATE_RUN : DINT
 *     TOL_PRIMAL, TOL_DUAL, TOL_PIVOT, TOL_SINGULAR, C_ZERO : REAL_T
 *     INNER_IN_DOMAIN, DOMAIN_IMPLIED, OUT_OF_DOMAIN_SAFE : BOOL
 *     lp_a[N_ROWS, NZ], lp_b0[N_ROWS], lp_e[N_PARAM, NX], domain_slack[N_DOMAIN],
 *     cold_basis[NZ], box_lower[NX], box_upper[NX], x_unit_inv[NX], u_unit[NU],
 *     gain_k[NU, NX], u_lower[NU], u_upper[NU] (a polytopic U: its bounding box),
 *     u_rows[N_U_ROWS, NU], u_rhs[N_U_ROWS] (a polytopic U's rows, normalised, unit
 *     norm; one unused entry for a box U), safe_input[NU]
 *   VAR (work variables)
 *     i, j, k, p, it, attempt, entering, leaving, degenerate, made, failure,
 *     run_result, swap : DINT
 *     s, v, t, t_max, best, l, worst, coefficient, outer : REAL_T
 *     in_box, in_omega_max, outside, in_dom, bad, finished, singular, bland,
 *     better, not_finite : BOOL
 *     xs[NX], bp[N_PARAM], z[NZ], cost[NZ], mult[NZ], d[NZ], rhs[NZ], tv[NZ] : REAL_T
 *     work[NZ], perm[NZ] : DINT;  m[NZ, NZ] : REAL_T
 *     pass : DINT; lp_solved, run_outer, outer_part, outer_warm, outer_ok, alone_done,
 *     boxed : BOOL; ro[NX], uo[NU] : REAL_T
 *     run_inner, inner_ok : BOOL; ri[NX], ui[NU] : REAL_T
 *   and the outer controller's piece its own (listed in its header).
 *
 * The inner controller (the C's icgen_inner_part) is the piece the generator puts in
 * place of each of the two comment lines "icgen: the inner controller" below: the gain
 * K (runtime-st/icgen_lp_inner_gain.st) or, on the upper level of a two-level law,
 * vertex control over C_s from its cold basis (runtime-st/icgen_lp_vertex.st on the
 * lower level's tables, see generator/src/codegen/st/two_level.rs). It reads ri
 * (normalised; x~ in the inner set, x~ - r' after the LP) and run_inner (TRUE), and
 * writes ui (the normalised input, before the box) and inner_ok (FALSE: its own solver
 * failed).
 *
 * Non-finite test: v - v is 0 for every finite v, NaN for NaN and both infinities.
 * AND and OR evaluate both operands in IEC 61131-3: no condition below relies on
 * short-circuit evaluation, and no division is evaluated whose divisor is not known
 * positive.
 *)
pivots := 0;
lp_solved := FALSE;
IF cold_start THEN
    FOR k := 0 TO NZ - 1 DO
        basis[k] := cold_basis[k];
    END_FOR;
END_IF;
not_finite := FALSE;
FOR i := 0 TO NX - 1 DO
    IF NOT ((x[i] - x[i]) = 0.0) THEN
        not_finite := TRUE;
    END_IF;
END_FOR;

IF not_finite THEN
    FOR i := 0 TO NU - 1 DO
        u[i] := safe_input[i];
    END_FOR;
    c := 1.0;
    status := STATUS_NOT_FINITE;
ELSE
    FOR i := 0 TO NX - 1 DO
        xs[i] := x[i] * x_unit_inv[i];
    END_FOR;
    (* The box first, so that the rows below only meet bounded states. *)
    in_box := TRUE;
    FOR i := 0 TO NX - 1 DO
        IF NOT (xs[i] >= box_lower[i] AND xs[i] <= box_upper[i]) THEN
            in_box := FALSE;
        END_IF;
    END_FOR;
    in_omega_max := TRUE;
    IF in_box THEN
        FOR i := 0 TO N_PARAM - 1 DO
            s := 0.0;
            FOR j := 0 TO NX - 1 DO
                s := s + lp_e[i, j] * xs[j];
            END_FOR;
            bp[i] := lp_b0[i] + s;
            IF NOT (bp[i] >= -TOL_PRIMAL) THEN
                in_omega_max := FALSE;
            END_IF;
        END_FOR;
    END_IF;
    (* The domain rows: skipped in Omega_max when it lies in the domain, and deferred to
       a failed LP when every solved LP implies them (DOMAIN_IMPLIED). *)
    IF NOT in_box THEN
        outside := TRUE;
    ELSIF (INNER_IN_DOMAIN AND in_omega_max) OR DOMAIN_IMPLIED THEN
        outside := FALSE;
    ELSE
        in_dom := TRUE;
        FOR i := 0 TO N_DOMAIN - 1 DO
            s := 0.0;
            FOR j := 0 TO NX - 1 DO
                s := s + lp_a[N_PARAM + i, j] * xs[j];
            END_FOR;
            v := s + lp_a[N_PARAM + i, NX];
            IF NOT (v <= domain_slack[i]) THEN
                in_dom := FALSE;
                EXIT;
            END_IF;
        END_FOR;
        outside := NOT in_dom;
    END_IF;

    IF outside THEN
        status := STATUS_OUT_OF_DOMAIN;
    ELSIF in_omega_max THEN
        (* In Omega_max: z = 0 is the only optimum, u = K x~ (the inner controller alone,
           the C's icgen_inner_part at x~; when it fails, status 3 and the outer
           controller alone below). *)
        FOR j := 0 TO NX - 1 DO
            ri[j] := xs[j];
        END_FOR;
        run_inner := TRUE;
(* icgen: the inner controller *)
        IF inner_ok THEN
            FOR i := 0 TO NU - 1 DO
                u[i] := ui[i];
            END_FOR;
            c := 0.0;
            status := STATUS_IN_DOMAIN;
        ELSE
            status := STATUS_SOLVER_FALLBACK;
        END_IF;
    ELSE
        (* The simplex: from the warm basis, and once more from the cold basis when the
           warm one is no valid start. *)
        FOR k := 0 TO NZ - 1 DO
            work[k] := basis[k];
        END_FOR;
        FOR attempt := 1 TO 2 DO
            made := 0;
            degenerate := 0;
            bland := FALSE;
            run_result := LP_FAILED;
            bad := FALSE;
            FOR k := 0 TO NZ - 1 DO
                IF work[k] < 0 OR work[k] >= N_ROWS THEN
                    bad := TRUE;
                END_IF;
                cost[k] := 0.0;
            END_FOR;
            cost[NZ - 1] := -1.0;
            finished := FALSE;
            IF bad THEN
                run_result := LP_BAD_START;
                finished := TRUE;
            END_IF;
            FOR it := 0 TO ITERATION_CAP DO
                IF NOT finished THEN
                    IF it = 0 THEN
                        failure := LP_BAD_START;
                    ELSE
                        failure := LP_FAILED;
                    END_IF;
                    entering := N_ROWS;
                    leaving := NZ;
                    worst := TOL_PRIMAL;
                    (* P M = L U of the basis matrix, in place. *)
                    FOR k := 0 TO NZ - 1 DO
                        FOR j := 0 TO NZ - 1 DO
                            m[k, j] := lp_a[work[k], j];
                        END_FOR;
                        perm[k] := k;
                    END_FOR;
                    singular := FALSE;
                    FOR k := 0 TO NZ - 1 DO
                        IF NOT singular THEN
                            p := k;
                            IF m[k, k] < 0.0 THEN
                                best := -m[k, k];
                            ELSE
                                best := m[k, k];
                            END_IF;
                            FOR i := k + 1 TO NZ - 1 DO
                                IF m[i, k] < 0.0 THEN
                                    v := -m[i, k];
                                ELSE
                                    v := m[i, k];
                                END_IF;
                                IF v > best THEN
                                    best := v;
                                    p := i;
                                END_IF;
                            END_FOR;
                            IF NOT (best >= TOL_SINGULAR) THEN
                                singular := TRUE;
                            ELSE
                                IF p <> k THEN
                                    swap := perm[k];
                                    perm[k] := perm[p];
                                    perm[p] := swap;
                                    FOR j := 0 TO NZ - 1 DO
                                        v := m[k, j];
                                        m[k, j] := m[p, j];
                                        m[p, j] := v;
                                    END_FOR;
                                END_IF;
                                FOR i := k + 1 TO NZ - 1 DO
                                    l := m[i, k] / m[k, k];
                                    m[i, k] := l;
                                    FOR j := k + 1 TO NZ - 1 DO
                                        m[i, j] := m[i, j] - l * m[k, j];
                                    END_FOR;
                                END_FOR;
                            END_IF;
                        END_IF;
                    END_FOR;
                    IF singular THEN
                        run_result := failure;
                        finished := TRUE;
                    END_IF;
                END_IF;
                IF NOT finished THEN
                    (* Multipliers: A_B^T mult = -e_c (U^T s = cost, L^T t = s, mult = P^T t). *)
                    FOR i := 0 TO NZ - 1 DO
                        s := cost[i];
                        FOR j := 0 TO NZ - 1 DO
                            IF j < i THEN
                                s := s - m[j, i] * tv[j];
                            END_IF;
                        END_FOR;
                        tv[i] := s / m[i, i];
                    END_FOR;
                    FOR i := NZ - 1 TO 0 BY -1 DO
                        s := tv[i];
                        FOR j := i + 1 TO NZ - 1 DO
                            s := s - m[j, i] * tv[j];
                        END_FOR;
                        tv[i] := s;
                    END_FOR;
                    FOR i := 0 TO NZ - 1 DO
                        mult[perm[i]] := tv[i];
                    END_FOR;
                    FOR k := 0 TO NZ - 1 DO
                        IF NOT (mult[k] >= -TOL_DUAL) THEN
                            run_result := failure;
                            finished := TRUE;
                        END_IF;
                    END_FOR;
                END_IF;
                IF NOT finished THEN
                    (* Vertex: A_B z = b_B (L w = P b, U z = w). *)
                    FOR k := 0 TO NZ - 1 DO
                        IF work[k] < N_PARAM THEN
                            rhs[k] := bp[work[k]];
                        ELSE
                            rhs[k] := lp_b0[work[k]];
                        END_IF;
                    END_FOR;
                    FOR i := 0 TO NZ - 1 DO
                        s := rhs[perm[i]];
                        FOR j := 0 TO NZ - 1 DO
                            IF j < i THEN
                                s := s - m[i, j] * z[j];
                            END_IF;
                        END_FOR;
                        z[i] := s;
                    END_FOR;
                    FOR i := NZ - 1 TO 0 BY -1 DO
                        s := z[i];
                        FOR j := i + 1 TO NZ - 1 DO
                            s := s - m[i, j] * z[j];
                        END_FOR;
                        z[i] := s / m[i, i];
                    END_FOR;
                    FOR k := 0 TO NZ - 1 DO
                        IF NOT ((z[k] - z[k]) = 0.0) THEN
                            run_result := failure;
                            finished := TRUE;
                        END_IF;
                    END_FOR;
                END_IF;
                IF NOT finished THEN
                    (* Pricing: the most violated row (Bland: the first violated one). *)
                    FOR i := 0 TO N_ROWS - 1 DO
                        s := 0.0;
                        FOR j := 0 TO NZ - 1 DO
                            s := s + lp_a[i, j] * z[j];
                        END_FOR;
                        IF i < N_PARAM THEN
                            v := s - bp[i];
                        ELSE
                            v := s - lp_b0[i];
                        END_IF;
                        IF v > worst AND NOT (bland AND entering <> N_ROWS) THEN
                            worst := v;
                            entering := i;
                        END_IF;
                    END_FOR;
                    IF entering = N_ROWS THEN
                        run_result := LP_OPTIMAL;
                        finished := TRUE;
                    ELSIF it = ITERATION_CAP THEN
                        run_result := LP_FAILED;
                        finished := TRUE;
                    END_IF;
                END_IF;
                IF NOT finished THEN
                    (* Ratio test (Harris): d = A_B^-T a_entering, the bound, then the
                       largest direction within it. *)
                    FOR i := 0 TO NZ - 1 DO
                        s := lp_a[entering, i];
                        FOR j := 0 TO NZ - 1 DO
                            IF j < i THEN
                                s := s - m[j, i] * tv[j];
                            END_IF;
                        END_FOR;
                        tv[i] := s / m[i, i];
                    END_FOR;
                    FOR i := NZ - 1 TO 0 BY -1 DO
                        s := tv[i];
                        FOR j := i + 1 TO NZ - 1 DO
                            s := s - m[j, i] * tv[j];
                        END_FOR;
                        tv[i] := s;
                    END_FOR;
                    FOR i := 0 TO NZ - 1 DO
                        d[perm[i]] := tv[i];
                    END_FOR;
                    t_max := -1.0;
                    FOR k := 0 TO NZ - 1 DO
                        IF d[k] > TOL_PIVOT THEN
                            t := (mult[k] + TOL_DUAL / 2.0) / d[k];
                            IF t_max < 0.0 OR t < t_max THEN
                                t_max := t;
                            END_IF;
                        END_IF;
                    END_FOR;
                    IF t_max < 0.0 THEN
                        (* No multiplier limits the step: the LP is infeasible. *)
                        run_result := LP_FAILED;
                        finished := TRUE;
                    END_IF;
                END_IF;
                IF NOT finished THEN
                    FOR k := 0 TO NZ - 1 DO
                        IF d[k] > TOL_PIVOT THEN
                            IF mult[k] / d[k] <= t_max THEN
                                IF leaving = NZ THEN
                                    better := TRUE;
                                ELSIF bland THEN
                                    better := work[k] < work[leaving];
                                ELSE
                                    better := d[k] > d[leaving] OR (d[k] = d[leaving] AND work[k] < work[leaving]);
                                END_IF;
                                IF better THEN
                                    leaving := k;
                                END_IF;
                            END_IF;
                        END_IF;
                    END_FOR;
                    IF leaving = NZ THEN
                        (* Unreachable: the k that attains t_max qualifies. *)
                        run_result := LP_FAILED;
                        finished := TRUE;
                    ELSE
                        IF mult[leaving] <= 0.0 THEN
                            degenerate := degenerate + 1;
                            IF degenerate >= DEGENERATE_RUN THEN
                                bland := TRUE;
                            END_IF;
                        ELSE
                            degenerate := 0;
                        END_IF;
                        work[leaving] := entering;
                        made := made + 1;
                    END_IF;
                END_IF;
            END_FOR;
            IF run_result = LP_BAD_START AND attempt = 1 THEN
                FOR k := 0 TO NZ - 1 DO
                    work[k] := cold_basis[k];
                END_FOR;
            ELSE
                EXIT;
            END_IF;
        END_FOR;
        pivots := made;

        IF run_result <> LP_OPTIMAL THEN
            in_dom := TRUE;
            IF DOMAIN_IMPLIED THEN
                FOR i := 0 TO N_DOMAIN - 1 DO
                    s := 0.0;
                    FOR j := 0 TO NX - 1 DO
                        s := s + lp_a[N_PARAM + i, j] * xs[j];
                    END_FOR;
                    v := s + lp_a[N_PARAM + i, NX];
                    IF NOT (v <= domain_slack[i]) THEN
                        in_dom := FALSE;
                        EXIT;
                    END_IF;
                END_FOR;
            END_IF;
            IF NOT in_dom THEN
                (* The status the domain test would have given before the LP; the
                   workspace is left as it is. *)
                status := STATUS_OUT_OF_DOMAIN;
            ELSE
                FOR k := 0 TO NZ - 1 DO
                    basis[k] := cold_basis[k];
                END_FOR;
                status := STATUS_SOLVER_FALLBACK;
            END_IF;
        ELSE
            FOR k := 0 TO NZ - 1 DO
                basis[k] := work[k];
            END_FOR;
            coefficient := z[NX];
            IF coefficient < 0.0 THEN
                coefficient := 0.0;
            ELSIF coefficient > 1.0 THEN
                coefficient := 1.0;
            END_IF;
            lp_solved := TRUE;
            status := STATUS_IN_DOMAIN;
        END_IF;
    END_IF;
END_IF;

(* The outer controller (the C's icgen_outer_part and icgen_outer_input), at most twice
   per call: on pass 1 its part at r' (z[0 .. NX - 1]) when the LP was solved with
   c > C_ZERO; the outer controller alone at x~ on the pass after a failure of that
   part, or on pass 1 for statuses 3 and (with the clamp policy) 1. Its piece reads
   run_outer, outer_part (TRUE: the part at ro with the coefficient; FALSE: alone at
   ro), outer_warm (TRUE: from the workspace's state, which it updates; FALSE: from the
   cold state, the workspace left alone) and ro, and writes uo (the normalised input,
   before the box) and outer_ok (FALSE: its own solver failed). *)
alone_done := FALSE;
FOR pass := 1 TO 2 DO
    run_outer := FALSE;
    IF pass = 1 AND lp_solved AND coefficient > C_ZERO THEN
        run_outer := TRUE;
        outer_part := TRUE;
        outer_warm := TRUE;
        FOR j := 0 TO NX - 1 DO
            ro[j] := z[j];
        END_FOR;
    ELSIF NOT alone_done AND (status = STATUS_SOLVER_FALLBACK OR (status = STATUS_OUT_OF_DOMAIN AND NOT OUT_OF_DOMAIN_SAFE)) THEN
        run_outer := TRUE;
        outer_part := FALSE;
        (* Outside the domain from the cold state, the workspace left as it is. *)
        outer_warm := status = STATUS_SOLVER_FALLBACK;
        FOR j := 0 TO NX - 1 DO
            ro[j] := xs[j];
        END_FOR;
    END_IF;
(* icgen: the outer controller *)
    IF run_outer THEN
        IF NOT outer_part THEN
            alone_done := TRUE;
        ELSIF NOT outer_ok THEN
            (* Its part failed at r': the outer controller alone on pass 2 (the LP's
               basis, optimal, stays). *)
            lp_solved := FALSE;
            status := STATUS_SOLVER_FALLBACK;
        END_IF;
    END_IF;
    IF pass = 1 AND lp_solved THEN
        (* The inner controller's part at x~ - r' (the C's icgen_inner_part after the
           outer part); when it fails, the outer controller alone on pass 2. *)
        FOR j := 0 TO NX - 1 DO
            ri[j] := xs[j] - z[j];
        END_FOR;
        run_inner := TRUE;
(* icgen: the inner controller *)
        IF NOT inner_ok THEN
            lp_solved := FALSE;
            status := STATUS_SOLVER_FALLBACK;
        END_IF;
    END_IF;
END_FOR;

IF lp_solved THEN
    (* u~ = u_part(r', c) + K (x~ - r') (the inner part ui), the part 0 when c <= C_ZERO. *)
    FOR i := 0 TO NU - 1 DO
        outer := 0.0;
        IF coefficient > C_ZERO THEN
            outer := uo[i];
        END_IF;
        u[i] := outer + ui[i];
    END_FOR;
    c := coefficient;
END_IF;
boxed := status = STATUS_IN_DOMAIN;
IF status = STATUS_OUT_OF_DOMAIN OR status = STATUS_SOLVER_FALLBACK THEN
    IF (status = STATUS_OUT_OF_DOMAIN AND OUT_OF_DOMAIN_SAFE) OR NOT outer_ok THEN
        (* The safe input (with the safe policy, or when the outer controller's own
           solver failed too). *)
        FOR i := 0 TO NU - 1 DO
            u[i] := safe_input[i];
        END_FOR;
    ELSE
        FOR i := 0 TO NU - 1 DO
            u[i] := uo[i];
        END_FOR;
        boxed := TRUE;
    END_IF;
    c := 1.0;
END_IF;
IF boxed THEN
    (* Into the box U (a polytopic U: its bounding box, then scaled radially into U, the
       C's icgen_into_input_box), then into the user's units. *)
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
