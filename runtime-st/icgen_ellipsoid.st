(*
 * icgen runtime ellipsoid kernel, IEC 61131-3 Structured Text: implicit interpolating
 * control over the convex hull of invariant ellipsoids (Sect. 4.7, Alg. 4.4; robust:
 * Sect. 5.6, Alg. 5.5), the decomposition (4.94)/(5.87) solved online: for exactly two
 * ellipsoids by a scalar root-finding on lambda_2, for three or more by a dual
 * log-barrier method. The statements of the function block body: no recursion, no
 * pointers, no dynamic memory, no library calls; every FOR loop ends at a constant.
 *
 * Written once by hand and copied verbatim into every emitted <prefix>.st of an
 * interpolation over ellipsoids. It is runtime-c/icgen_ellipsoid.c step by step, with
 * the same operations in the same order (see that file for the problem, the method,
 * every rule, the fallbacks and the status codes), so that the ST and the C give the
 * same bits: the same gauges |L_i^-1 x~|, the same square root without a library;
 * for two ellipsoids (EL_PAIR) the same Newton steps of lambda_2, inner problems
 * (v = Sigma^-1 b or the secular equation, the scaling onto |v| = lambda), tangent test,
 * trial weights with their growing pad and exact tests; for three or more the same
 * gradient, Hessian and Cholesky factorisation (in place, column by column), the same
 * triangular solves and Newton decrement, the same growth of tau, damped steps and
 * halvings, the same infeasibility proof and primal point; the same input (4.90), step
 * cap, fallbacks and statuses 0 - 4. The differences, none of which changes a decision
 * or a number:
 *   - ST has no functions inside a function block, so the C's calls are inlined: the
 *     square root at each of its places (the gauges, the Cholesky pivot, the Newton
 *     decrement, the norms of the scalar method), the cones' slacks at the start point
 *     and at each trial point, the primal point after the step loop (the C computes it
 *     where the loop stops at the final centre, from the same slacks and tau), the
 *     scalar method's inner problem and exact test once each in a loop of two passes
 *     per Newton step (pass 1 at lambda, pass 2 at the trial weight: the C's two calls
 *     of each, in the same order), controller j alone and the input (4.90) once at the
 *     end for every path that uses them;
 *   - the C's struct of slacks is the arrays at_v, at_head, at_q (and nt_v, nt_head,
 *     nt_q for the trial point); the C's "at = next" copies them entry by entry (exact);
 *   - the C's dy[b] += -coeff * h[b][a] is written dy[b] := dy[b] + (-coeff) * h[b, a],
 *     the same operations.
 * The work variables are the function block's own; every call writes each one before it
 * reads it, so no result depends on an earlier call.
 *
 * The function block provides (REAL_T is LREAL: implicit laws are emitted in double):
 *   VAR_INPUT  x : ARRAY[0..NX - 1] OF REAL_T (or, for an input-output plant, a VAR
 *              computed from the history)
 *   VAR_OUTPUT u : ARRAY[0..NU - 1] OF REAL_T; status : INT;
 *              lambda : ARRAY[0..N_CONTROLLERS - 1] OF REAL_T (lambda_1 .. lambda_s of
 *              the decomposition used: 0 for the safe input); steps : DINT (the Newton
 *              steps of this call)
 *   VAR CONSTANT
 *     STATUS_IN_DOMAIN (0), STATUS_OUT_OF_DOMAIN (1), STATUS_NOT_FINITE (2),
 *     STATUS_SOLVER_FALLBACK (3), STATUS_SOLVER_FALLBACK_INPUT_ONLY (4) : INT
 *     EL_SOLVED (0), EL_INFEASIBLE (1), EL_FAILED (2) : DINT
 *     NX, NU, N_U_ROWS (0 for a box U), N1 (= NX + 1, the dual variables
 *     y = (d, mu), the array yd), N_CONTROLLERS,
 *     MAX_STEPS, MAX_HALVINGS, SECULAR_MAX_STEPS : DINT
 *     TAU_START, GROWTH, TAU_MAX, CENTRED, FINAL_CENTRED, INFEASIBLE_MARGIN,
 *     SECULAR_TOL, CONVERGED, PAD, PAD_GROWTH, PAD_MAX, PAIR_MARGIN, TWO_64, TWO_M64,
 *     TWO_32, TWO_M32 : REAL_T
 *     EL_PAIR (two ellipsoids: the scalar method), OUT_OF_DOMAIN_SAFE : BOOL
 *     el_p[N_CONTROLLERS, NX, NX] (P_i, normalised), el_l_inv[N_CONTROLLERS, NX, NX]
 *     (L_i^-1, P_i = L_i L_i'), gains[N_CONTROLLERS, NU, NX], saturated[N_CONTROLLERS]
 *     (1 or 0), x_unit_inv[NX], u_unit[NU], u_lower[NU], u_upper[NU] (the box U,
 *     normalised; a polytopic U: its bounding box), u_rows[N_U_ROWS, NU],
 *     u_rhs[N_U_ROWS] (a polytopic U's rows, unit norm; one unused entry for a box U),
 *     safe_input[NU] (the user's units), el_t[NX, NX] (T = U' L_1^-1),
 *     el_sigma[NX] (the singular values of L_1^-1 L_2 = U Sigma V'), el_w[NX, NX]
 *     (W = L_2 V; the three all 0, and unused, for three or more ellipsoids)
 *   VAR (work variables)
 *     i, j, k, a, b, ctl, sk, newton, pass, run_result, alone_j : DINT
 *     s, v, sv, sc, sy, sq, gv, c, head, q, tau, w, ww, cw, factor, denom, coeff, dotv,
 *     decrement, alpha, outer, kr, lo, hi; lam, pad_now, wt, trial, delta, fv, hv,
 *     mu_lambda, slope, tl, tr, tmin, mu, nv, s3, sg, dd, dmu, scale, res, norm_b,
 *     norm_sb, sigma_max2 : REAL_T
 *     not_finite, do_barrier, do_alone, do_input, do_outside, feasible, positive,
 *     moved, at_centre, finished, found, try_accept : BOOL
 *     xs[NX], yd[N1], cand[N1], g[N1], dy[N1], gi[N1], h[N1, N1], r[N_CONTROLLERS, NX],
 *     at_v[N_CONTROLLERS, NX], at_head[N_CONTROLLERS], at_q[N_CONTROLLERS],
 *     nt_v[N_CONTROLLERS, NX], nt_head[N_CONTROLLERS], nt_q[N_CONTROLLERS]; bv[NX] (the
 *     C's b), sb[NX], vv[NX] (the C's v) : REAL_T
 *
 * Non-finite test: v - v is 0 for every finite v, NaN for NaN and both infinities.
 * AND and OR evaluate both operands in IEC 61131-3: no condition below relies on
 * short-circuit evaluation. Every comparison is written so that a NaN takes the failing
 * branch, as in the C. The divisors are the positive slacks q_i and heads c_i - mu of
 * strictly feasible cones, the positive pivots of the factorisation, tau * q_i, and in
 * the square root positive numbers; in the scalar method the singular values (positive),
 * sigma_i^2 + mu >= sigma_i^2, the positive weight, the norm nv > wt, the sum s3 of
 * positive terms, h and the negative slope (the C divides by the same numbers).
 *)
steps := 0;
not_finite := FALSE;
FOR i := 0 TO NX - 1 DO
    IF NOT ((x[i] - x[i]) = 0.0) THEN
        not_finite := TRUE;
    END_IF;
END_FOR;
do_barrier := FALSE;
do_alone := FALSE;
do_input := FALSE;
do_outside := FALSE;
alone_j := 0;
run_result := EL_FAILED;

IF not_finite THEN
    FOR k := 0 TO NU - 1 DO
        u[k] := safe_input[k];
    END_FOR;
    FOR k := 0 TO N_CONTROLLERS - 1 DO
        lambda[k] := 0.0;
    END_FOR;
    status := STATUS_NOT_FINITE;
ELSE
    FOR i := 0 TO NX - 1 DO
        xs[i] := x[i] * x_unit_inv[i];
    END_FOR;
    (* Inside E(P_1) (|L_1^-1 x~| <= 1) the first controller alone, no iteration. *)
    s := 0.0;
    FOR a := 0 TO NX - 1 DO
        v := 0.0;
        FOR j := 0 TO NX - 1 DO
            v := v + el_l_inv[0, a, j] * xs[j];
        END_FOR;
        s := s + v * v;
    END_FOR;
    sv := s;
    (* gv := the square root of sv without a library: sv brought into [1, 4) by exact
       powers of two, then three Newton steps from the minimax quadratic c0 + c1 sv +
       c2 sv^2 (the C's icgen_sqrt); the same statements at every square root below. *)
    IF NOT (sv > 0.0) OR NOT ((sv - sv) = 0.0) THEN
        IF sv = sv AND sv <= 0.0 THEN
            sq := 0.0;
        ELSE
            sq := sv;
        END_IF;
    ELSE
        sc := 1.0;
        FOR sk := 0 TO 16 DO
            IF NOT (sv >= TWO_64) THEN
                EXIT;
            END_IF;
            sv := sv * TWO_M64;
            sc := sc * TWO_32;
        END_FOR;
        FOR sk := 0 TO 17 DO
            IF NOT (sv < TWO_M64) THEN
                EXIT;
            END_IF;
            sv := sv * TWO_64;
            sc := sc * TWO_M32;
        END_FOR;
        FOR sk := 0 TO 32 DO
            IF NOT (sv >= 4.0) THEN
                EXIT;
            END_IF;
            sv := sv * 0.25;
            sc := sc * 2.0;
        END_FOR;
        FOR sk := 0 TO 32 DO
            IF NOT (sv < 1.0) THEN
                EXIT;
            END_IF;
            sv := sv * 4.0;
            sc := sc * 0.5;
        END_FOR;
        sy := 0.5185571295045823 + sv * (0.5260112405011804 + sv * (-0.03954130180070492));
        FOR sk := 0 TO 2 DO
            sy := 0.5 * (sy + sv / sy);
        END_FOR;
        sq := sy * sc;
    END_IF;
    gv := sq;
    IF gv <= 1.0 THEN
        alone_j := 0;
        do_alone := TRUE;
        do_input := TRUE;
        status := STATUS_IN_DOMAIN;
    ELSE
        do_barrier := TRUE;
    END_IF;
END_IF;

(* Three or more ellipsoids: the barrier method from the strictly feasible y = (0, -1)
   (the C's icgen_el_barrier). *)
IF do_barrier AND NOT EL_PAIR THEN
    tau := TAU_START;
    at_centre := FALSE;
    finished := FALSE;
    FOR a := 0 TO N1 - 1 DO
        IF a = NX THEN
            yd[a] := -1.0;
        ELSE
            yd[a] := 0.0;
        END_IF;
    END_FOR;
    (* The slacks at y: P_i d, c_i - mu and q_i = (c_i - mu)^2 - d'P_i d, as long as
       every cone is strictly feasible (a NaN is not). *)
    feasible := TRUE;
    FOR i := 0 TO N_CONTROLLERS - 1 DO
        IF i = 0 THEN
            c := 0.0;
        ELSE
            c := 1.0;
        END_IF;
        FOR a := 0 TO NX - 1 DO
            s := 0.0;
            FOR j := 0 TO NX - 1 DO
                s := s + el_p[i, a, j] * yd[j];
            END_FOR;
            at_v[i, a] := s;
        END_FOR;
        head := c - yd[NX];
        s := 0.0;
        FOR j := 0 TO NX - 1 DO
            s := s + yd[j] * at_v[i, j];
        END_FOR;
        q := head * head - s;
        IF NOT (head > 0.0 AND q > 0.0) THEN
            feasible := FALSE;
            EXIT;
        END_IF;
        at_head[i] := head;
        at_q[i] := q;
    END_FOR;
    IF NOT feasible THEN
        run_result := EL_FAILED;
        finished := TRUE;
    END_IF;

    FOR newton := 1 TO MAX_STEPS DO
        IF finished THEN
            EXIT;
        END_IF;
        (* Gradient and Hessian of f_tau. *)
        FOR a := 0 TO NX - 1 DO
            g[a] := -tau * xs[a];
        END_FOR;
        g[NX] := -tau;
        FOR a := 0 TO N1 - 1 DO
            FOR b := 0 TO N1 - 1 DO
                h[a, b] := 0.0;
            END_FOR;
        END_FOR;
        FOR i := 0 TO N_CONTROLLERS - 1 DO
            w := 2.0 / at_q[i];
            ww := w * w;
            FOR a := 0 TO NX - 1 DO
                g[a] := g[a] + w * at_v[i, a];
                gi[a] := at_v[i, a] + 0.0;
            END_FOR;
            g[NX] := g[NX] + w * at_head[i];
            gi[NX] := at_head[i] + 0.0;
            FOR a := 0 TO NX - 1 DO
                FOR b := 0 TO NX - 1 DO
                    h[a, b] := h[a, b] + w * el_p[i, a, b];
                END_FOR;
            END_FOR;
            h[NX, NX] := h[NX, NX] - w;
            FOR b := 0 TO N1 - 1 DO
                cw := ww * gi[b];
                FOR a := 0 TO N1 - 1 DO
                    h[a, b] := h[a, b] + cw * gi[a];
                END_FOR;
            END_FOR;
        END_FOR;
        (* H = L L' in place (the lower triangle), column by column. *)
        positive := TRUE;
        FOR b := 0 TO N1 - 1 DO
            FOR k := 0 TO N1 - 1 DO
                IF k >= b THEN
                    EXIT;
                END_IF;
                factor := -h[b, k];
                FOR a := b TO N1 - 1 DO
                    h[a, b] := h[a, b] + factor * h[a, k];
                END_FOR;
            END_FOR;
            IF NOT (h[b, b] > 0.0) THEN
                positive := FALSE;
                EXIT;
            END_IF;
            sv := h[b, b];
            (* denom := the square root of sv (the C's icgen_sqrt). *)
            IF NOT (sv > 0.0) OR NOT ((sv - sv) = 0.0) THEN
                IF sv = sv AND sv <= 0.0 THEN
                    sq := 0.0;
                ELSE
                    sq := sv;
                END_IF;
            ELSE
                sc := 1.0;
                FOR sk := 0 TO 16 DO
                    IF NOT (sv >= TWO_64) THEN
                        EXIT;
                    END_IF;
                    sv := sv * TWO_M64;
                    sc := sc * TWO_32;
                END_FOR;
                FOR sk := 0 TO 17 DO
                    IF NOT (sv < TWO_M64) THEN
                        EXIT;
                    END_IF;
                    sv := sv * TWO_64;
                    sc := sc * TWO_M32;
                END_FOR;
                FOR sk := 0 TO 32 DO
                    IF NOT (sv >= 4.0) THEN
                        EXIT;
                    END_IF;
                    sv := sv * 0.25;
                    sc := sc * 2.0;
                END_FOR;
                FOR sk := 0 TO 32 DO
                    IF NOT (sv < 1.0) THEN
                        EXIT;
                    END_IF;
                    sv := sv * 4.0;
                    sc := sc * 0.5;
                END_FOR;
                sy := 0.5185571295045823 + sv * (0.5260112405011804 + sv * (-0.03954130180070492));
                FOR sk := 0 TO 2 DO
                    sy := 0.5 * (sy + sv / sy);
                END_FOR;
                sq := sy * sc;
            END_IF;
            denom := sq;
            h[b, b] := denom;
            FOR a := b + 1 TO N1 - 1 DO
                h[a, b] := h[a, b] / denom;
            END_FOR;
        END_FOR;
        IF NOT positive THEN
            steps := newton - 1;
            run_result := EL_FAILED;
            finished := TRUE;
            EXIT;
        END_IF;
        (* The step -H^-1 g: L z = g by columns, then L' s = z, then negated. *)
        FOR a := 0 TO N1 - 1 DO
            dy[a] := g[a] + 0.0;
        END_FOR;
        FOR a := 0 TO N1 - 1 DO
            coeff := dy[a] / h[a, a];
            dy[a] := coeff;
            FOR b := a + 1 TO N1 - 1 DO
                dy[b] := dy[b] + (-coeff) * h[b, a];
            END_FOR;
        END_FOR;
        FOR a := N1 - 1 TO 0 BY -1 DO
            dotv := 0.0;
            FOR b := a + 1 TO N1 - 1 DO
                dotv := dotv + h[b, a] * dy[b];
            END_FOR;
            dy[a] := (dy[a] - dotv) / h[a, a];
        END_FOR;
        decrement := 0.0;
        FOR a := 0 TO N1 - 1 DO
            dy[a] := -dy[a];
            decrement := decrement + g[a] * dy[a];
        END_FOR;
        decrement := -decrement;
        IF decrement > 0.0 THEN
            sv := decrement;
        ELSE
            sv := 0.0;
        END_IF;
        (* decrement := the square root of sv (the C's icgen_sqrt). *)
        IF NOT (sv > 0.0) OR NOT ((sv - sv) = 0.0) THEN
            IF sv = sv AND sv <= 0.0 THEN
                sq := 0.0;
            ELSE
                sq := sv;
            END_IF;
        ELSE
            sc := 1.0;
            FOR sk := 0 TO 16 DO
                IF NOT (sv >= TWO_64) THEN
                    EXIT;
                END_IF;
                sv := sv * TWO_M64;
                sc := sc * TWO_32;
            END_FOR;
            FOR sk := 0 TO 17 DO
                IF NOT (sv < TWO_M64) THEN
                    EXIT;
                END_IF;
                sv := sv * TWO_64;
                sc := sc * TWO_M32;
            END_FOR;
            FOR sk := 0 TO 32 DO
                IF NOT (sv >= 4.0) THEN
                    EXIT;
                END_IF;
                sv := sv * 0.25;
                sc := sc * 2.0;
            END_FOR;
            FOR sk := 0 TO 32 DO
                IF NOT (sv < 1.0) THEN
                    EXIT;
                END_IF;
                sv := sv * 4.0;
                sc := sc * 0.5;
            END_FOR;
            sy := 0.5185571295045823 + sv * (0.5260112405011804 + sv * (-0.03954130180070492));
            FOR sk := 0 TO 2 DO
                sy := 0.5 * (sy + sv / sy);
            END_FOR;
            sq := sy * sc;
        END_IF;
        decrement := sq;
        IF tau >= TAU_MAX AND decrement <= FINAL_CENTRED THEN
            (* The final centre: the primal point below. *)
            steps := newton - 1;
            at_centre := TRUE;
            finished := TRUE;
            EXIT;
        ELSIF tau < TAU_MAX AND decrement <= CENTRED THEN
            (* Centred: tau grows, the step is not taken. *)
            tau := tau * GROWTH;
        ELSE
            IF decrement > 0.25 THEN
                alpha := 1.0 / (1.0 + decrement);
            ELSE
                alpha := 1.0;
            END_IF;
            moved := FALSE;
            FOR k := 0 TO MAX_HALVINGS - 1 DO
                FOR a := 0 TO N1 - 1 DO
                    cand[a] := yd[a] + dy[a] * alpha;
                END_FOR;
                (* The slacks at the trial point, as at the start point. *)
                feasible := TRUE;
                FOR i := 0 TO N_CONTROLLERS - 1 DO
                    IF i = 0 THEN
                        c := 0.0;
                    ELSE
                        c := 1.0;
                    END_IF;
                    FOR a := 0 TO NX - 1 DO
                        s := 0.0;
                        FOR j := 0 TO NX - 1 DO
                            s := s + el_p[i, a, j] * cand[j];
                        END_FOR;
                        nt_v[i, a] := s;
                    END_FOR;
                    head := c - cand[NX];
                    s := 0.0;
                    FOR j := 0 TO NX - 1 DO
                        s := s + cand[j] * nt_v[i, j];
                    END_FOR;
                    q := head * head - s;
                    IF NOT (head > 0.0 AND q > 0.0) THEN
                        feasible := FALSE;
                        EXIT;
                    END_IF;
                    nt_head[i] := head;
                    nt_q[i] := q;
                END_FOR;
                IF feasible THEN
                    moved := TRUE;
                    EXIT;
                END_IF;
                alpha := alpha * 0.5;
            END_FOR;
            IF NOT moved THEN
                steps := newton;
                run_result := EL_FAILED;
                finished := TRUE;
                EXIT;
            END_IF;
            FOR a := 0 TO N1 - 1 DO
                yd[a] := cand[a] + 0.0;
            END_FOR;
            FOR i := 0 TO N_CONTROLLERS - 1 DO
                FOR a := 0 TO NX - 1 DO
                    at_v[i, a] := nt_v[i, a];
                END_FOR;
                at_head[i] := nt_head[i];
                at_q[i] := nt_q[i];
            END_FOR;
            (* A strictly dual-feasible point above the primal bound 1 proves x~
               outside. *)
            s := 0.0;
            FOR j := 0 TO NX - 1 DO
                s := s + yd[j] * xs[j];
            END_FOR;
            IF s + yd[NX] > 1.0 + INFEASIBLE_MARGIN THEN
                steps := newton;
                run_result := EL_INFEASIBLE;
                finished := TRUE;
                EXIT;
            END_IF;
        END_IF;
    END_FOR;
    IF NOT finished THEN
        (* The step cap. *)
        steps := MAX_STEPS;
        run_result := EL_FAILED;
    END_IF;

    (* The primal point of the final centre, the first piece taking the residuals;
       failed when it does not fit in lambda_1 E(P_1). *)
    IF at_centre THEN
        outer := 0.0;
        FOR a := 0 TO NX - 1 DO
            r[0, a] := xs[a] + 0.0;
        END_FOR;
        FOR i := 1 TO N_CONTROLLERS - 1 DO
            head := at_head[i];
            lambda[i] := 2.0 * head / (tau * at_q[i]);
            FOR a := 0 TO NX - 1 DO
                r[i, a] := at_v[i, a] * (lambda[i] / head);
            END_FOR;
            outer := outer + lambda[i];
            FOR a := 0 TO NX - 1 DO
                r[0, a] := r[0, a] - r[i, a];
            END_FOR;
        END_FOR;
        lambda[0] := 1.0 - outer;
        s := 0.0;
        FOR a := 0 TO NX - 1 DO
            v := 0.0;
            FOR j := 0 TO NX - 1 DO
                v := v + el_l_inv[0, a, j] * r[0, j];
            END_FOR;
            s := s + v * v;
        END_FOR;
        sv := s;
        (* gv := the square root of sv (the C's icgen_sqrt). *)
        IF NOT (sv > 0.0) OR NOT ((sv - sv) = 0.0) THEN
            IF sv = sv AND sv <= 0.0 THEN
                sq := 0.0;
            ELSE
                sq := sv;
            END_IF;
        ELSE
            sc := 1.0;
            FOR sk := 0 TO 16 DO
                IF NOT (sv >= TWO_64) THEN
                    EXIT;
                END_IF;
                sv := sv * TWO_M64;
                sc := sc * TWO_32;
            END_FOR;
            FOR sk := 0 TO 17 DO
                IF NOT (sv < TWO_M64) THEN
                    EXIT;
                END_IF;
                sv := sv * TWO_64;
                sc := sc * TWO_M32;
            END_FOR;
            FOR sk := 0 TO 32 DO
                IF NOT (sv >= 4.0) THEN
                    EXIT;
                END_IF;
                sv := sv * 0.25;
                sc := sc * 2.0;
            END_FOR;
            FOR sk := 0 TO 32 DO
                IF NOT (sv < 1.0) THEN
                    EXIT;
                END_IF;
                sv := sv * 4.0;
                sc := sc * 0.5;
            END_FOR;
            sy := 0.5185571295045823 + sv * (0.5260112405011804 + sv * (-0.03954130180070492));
            FOR sk := 0 TO 2 DO
                sy := 0.5 * (sy + sv / sy);
            END_FOR;
            sq := sy * sc;
        END_IF;
        gv := sq;
        IF NOT (lambda[0] >= 0.0 AND gv <= lambda[0]) THEN
            run_result := EL_FAILED;
        ELSE
            run_result := EL_SOLVED;
        END_IF;
    END_IF;
END_IF;

(* Two ellipsoids: the scalar method on lambda = lambda_2 (the C's icgen_el_pair), from
   lambda = 0, b = T x~ and Sigma b. Each Newton step is one loop of two passes: pass 1
   at lambda (the C's inner problem, or at lambda = 0 the norms of b and Sigma b; then
   the tangent test, the Newton step Delta, or the exact test where f is not positive),
   pass 2, when Delta <= CONVERGED, at the trial weight lambda + 2 Delta + pad (the inner
   problem and the exact test), as the C calls them. *)
IF do_barrier AND EL_PAIR THEN
    finished := FALSE;
    run_result := EL_FAILED;
    sigma_max2 := 0.0;
    FOR a := 0 TO NX - 1 DO
        sv := el_sigma[a] * el_sigma[a];
        s := 0.0;
        FOR j := 0 TO NX - 1 DO
            s := s + el_t[a, j] * xs[j];
        END_FOR;
        bv[a] := s;
        sb[a] := el_sigma[a] * bv[a];
        IF sv > sigma_max2 THEN
            sigma_max2 := sv;
        END_IF;
    END_FOR;
    s := 0.0;
    FOR j := 0 TO NX - 1 DO
        s := s + bv[j] * bv[j];
    END_FOR;
    sv := s;
    (* norm_b := the square root of sv (the C's icgen_sqrt). *)
    IF NOT (sv > 0.0) OR NOT ((sv - sv) = 0.0) THEN
        IF sv = sv AND sv <= 0.0 THEN
            sq := 0.0;
        ELSE
            sq := sv;
        END_IF;
    ELSE
        sc := 1.0;
        FOR sk := 0 TO 16 DO
            IF NOT (sv >= TWO_64) THEN
                EXIT;
            END_IF;
            sv := sv * TWO_M64;
            sc := sc * TWO_32;
        END_FOR;
        FOR sk := 0 TO 17 DO
            IF NOT (sv < TWO_M64) THEN
                EXIT;
            END_IF;
            sv := sv * TWO_64;
            sc := sc * TWO_M32;
        END_FOR;
        FOR sk := 0 TO 32 DO
            IF NOT (sv >= 4.0) THEN
                EXIT;
            END_IF;
            sv := sv * 0.25;
            sc := sc * 2.0;
        END_FOR;
        FOR sk := 0 TO 32 DO
            IF NOT (sv < 1.0) THEN
                EXIT;
            END_IF;
            sv := sv * 4.0;
            sc := sc * 0.5;
        END_FOR;
        sy := 0.5185571295045823 + sv * (0.5260112405011804 + sv * (-0.03954130180070492));
        FOR sk := 0 TO 2 DO
            sy := 0.5 * (sy + sv / sy);
        END_FOR;
        sq := sy * sc;
    END_IF;
    norm_b := sq;
    s := 0.0;
    FOR j := 0 TO NX - 1 DO
        s := s + sb[j] * sb[j];
    END_FOR;
    sv := s;
    (* norm_sb := the square root of sv (the C's icgen_sqrt). *)
    IF NOT (sv > 0.0) OR NOT ((sv - sv) = 0.0) THEN
        IF sv = sv AND sv <= 0.0 THEN
            sq := 0.0;
        ELSE
            sq := sv;
        END_IF;
    ELSE
        sc := 1.0;
        FOR sk := 0 TO 16 DO
            IF NOT (sv >= TWO_64) THEN
                EXIT;
            END_IF;
            sv := sv * TWO_M64;
            sc := sc * TWO_32;
        END_FOR;
        FOR sk := 0 TO 17 DO
            IF NOT (sv < TWO_M64) THEN
                EXIT;
            END_IF;
            sv := sv * TWO_64;
            sc := sc * TWO_M32;
        END_FOR;
        FOR sk := 0 TO 32 DO
            IF NOT (sv >= 4.0) THEN
                EXIT;
            END_IF;
            sv := sv * 0.25;
            sc := sc * 2.0;
        END_FOR;
        FOR sk := 0 TO 32 DO
            IF NOT (sv < 1.0) THEN
                EXIT;
            END_IF;
            sv := sv * 4.0;
            sc := sc * 0.5;
        END_FOR;
        sy := 0.5185571295045823 + sv * (0.5260112405011804 + sv * (-0.03954130180070492));
        FOR sk := 0 TO 2 DO
            sy := 0.5 * (sy + sv / sy);
        END_FOR;
        sq := sy * sc;
    END_IF;
    norm_sb := sq;
    lam := 0.0;
    pad_now := PAD;
    FOR newton := 1 TO MAX_STEPS DO
        steps := newton;
        FOR pass := 1 TO 2 DO
            IF pass = 2 THEN
                IF NOT (delta <= CONVERGED) THEN
                    EXIT;
                END_IF;
            END_IF;
            IF pass = 1 THEN
                wt := lam;
            ELSE
                trial := lam + 2.0 * delta + pad_now;
                IF trial > 1.0 THEN
                    trial := 1.0;
                END_IF;
                wt := trial;
            END_IF;
            IF pass = 2 OR lam > 0.0 THEN
                (* The inner problem at wt > 0: v, h = |b - Sigma v| and mu wt. *)
                mu := 0.0;
                hv := 0.0;
                FOR i := 0 TO NX - 1 DO
                    vv[i] := bv[i] / el_sigma[i];
                END_FOR;
                s := 0.0;
                FOR j := 0 TO NX - 1 DO
                    s := s + vv[j] * vv[j];
                END_FOR;
                IF s > wt * wt THEN
                    nv := wt;
                    (* mu starts at max(0, |Sigma b| / wt - sigma_max^2), a lower bound of the
                       root (the C's icgen_el_mu_start). *)
                    dmu := norm_sb / wt - sigma_max2;
                    IF dmu > 0.0 THEN
                        mu := dmu;
                    ELSE
                        mu := 0.0;
                    END_IF;
                    FOR k := 0 TO SECULAR_MAX_STEPS - 1 DO
                        s3 := 0.0;
                        FOR i := 0 TO NX - 1 DO
                            sg := el_sigma[i];
                            dd := 1.0 / (sg * sg + mu);
                            vv[i] := sg * bv[i] * dd;
                            s3 := s3 + vv[i] * vv[i] * dd;
                        END_FOR;
                        s := 0.0;
                        FOR j := 0 TO NX - 1 DO
                            s := s + vv[j] * vv[j];
                        END_FOR;
                        sv := s;
                        (* nv := the square root of sv (the C's icgen_sqrt). *)
                        IF NOT (sv > 0.0) OR NOT ((sv - sv) = 0.0) THEN
                            IF sv = sv AND sv <= 0.0 THEN
                                sq := 0.0;
                            ELSE
                                sq := sv;
                            END_IF;
                        ELSE
                            sc := 1.0;
                            FOR sk := 0 TO 16 DO
                                IF NOT (sv >= TWO_64) THEN
                                    EXIT;
                                END_IF;
                                sv := sv * TWO_M64;
                                sc := sc * TWO_32;
                            END_FOR;
                            FOR sk := 0 TO 17 DO
                                IF NOT (sv < TWO_M64) THEN
                                    EXIT;
                                END_IF;
                                sv := sv * TWO_64;
                                sc := sc * TWO_M32;
                            END_FOR;
                            FOR sk := 0 TO 32 DO
                                IF NOT (sv >= 4.0) THEN
                                    EXIT;
                                END_IF;
                                sv := sv * 0.25;
                                sc := sc * 2.0;
                            END_FOR;
                            FOR sk := 0 TO 32 DO
                                IF NOT (sv < 1.0) THEN
                                    EXIT;
                                END_IF;
                                sv := sv * 4.0;
                                sc := sc * 0.5;
                            END_FOR;
                            sy := 0.5185571295045823 + sv * (0.5260112405011804 + sv * (-0.03954130180070492));
                            FOR sk := 0 TO 2 DO
                                sy := 0.5 * (sy + sv / sy);
                            END_FOR;
                            sq := sy * sc;
                        END_IF;
                        nv := sq;
                        IF NOT (nv > wt) THEN
                            EXIT;
                        END_IF;
                        dmu := (nv / wt - 1.0) * (nv * nv) / s3;
                        IF NOT (dmu > SECULAR_TOL * mu) THEN
                            EXIT;
                        END_IF;
                        mu := mu + dmu;
                    END_FOR;
                    IF nv > wt THEN
                        scale := wt / nv;
                        FOR i := 0 TO NX - 1 DO
                            vv[i] := vv[i] * scale;
                        END_FOR;
                    END_IF;
                END_IF;
                FOR i := 0 TO NX - 1 DO
                    res := bv[i] - el_sigma[i] * vv[i];
                    hv := hv + res * res;
                END_FOR;
                mu_lambda := mu * wt;
                sv := hv;
                (* hv := the square root of sv (the C's icgen_sqrt). *)
                IF NOT (sv > 0.0) OR NOT ((sv - sv) = 0.0) THEN
                    IF sv = sv AND sv <= 0.0 THEN
                        sq := 0.0;
                    ELSE
                        sq := sv;
                    END_IF;
                ELSE
                    sc := 1.0;
                    FOR sk := 0 TO 16 DO
                        IF NOT (sv >= TWO_64) THEN
                            EXIT;
                        END_IF;
                        sv := sv * TWO_M64;
                        sc := sc * TWO_32;
                    END_FOR;
                    FOR sk := 0 TO 17 DO
                        IF NOT (sv < TWO_M64) THEN
                            EXIT;
                        END_IF;
                        sv := sv * TWO_64;
                        sc := sc * TWO_M32;
                    END_FOR;
                    FOR sk := 0 TO 32 DO
                        IF NOT (sv >= 4.0) THEN
                            EXIT;
                        END_IF;
                        sv := sv * 0.25;
                        sc := sc * 2.0;
                    END_FOR;
                    FOR sk := 0 TO 32 DO
                        IF NOT (sv < 1.0) THEN
                            EXIT;
                        END_IF;
                        sv := sv * 4.0;
                        sc := sc * 0.5;
                    END_FOR;
                    sy := 0.5185571295045823 + sv * (0.5260112405011804 + sv * (-0.03954130180070492));
                    FOR sk := 0 TO 2 DO
                        sy := 0.5 * (sy + sv / sy);
                    END_FOR;
                    sq := sy * sc;
                END_IF;
                hv := sq;
            ELSE
                (* lambda = 0: v = 0, h = |b|, mu lambda = |Sigma b| (computed before the loop). *)
                FOR a := 0 TO NX - 1 DO
                    vv[a] := 0.0;
                END_FOR;
                hv := norm_b;
                mu_lambda := norm_sb;
            END_IF;
            try_accept := pass = 2;
            IF pass = 1 THEN
                fv := hv + lam - 1.0;
                IF fv > 0.0 THEN
                    slope := 1.0 - mu_lambda / hv;
                    (* The tangent's least value on [0, 1] bounds f from below (f is
                       convex). *)
                    tl := slope * (1.0 - lam);
                    tr := (-slope) * lam;
                    IF tl < tr THEN
                        tmin := tl;
                    ELSE
                        tmin := tr;
                    END_IF;
                    IF fv + tmin > PAIR_MARGIN THEN
                        run_result := EL_INFEASIBLE;
                        finished := TRUE;
                        EXIT;
                    END_IF;
                    IF NOT (slope < 0.0) THEN
                        run_result := EL_FAILED;
                        finished := TRUE;
                        EXIT;
                    END_IF;
                    delta := (-fv) / slope;
                ELSE
                    try_accept := TRUE;
                END_IF;
            END_IF;
            IF try_accept THEN
                (* The exact test of r_2 = W v: lambda_2 = |L_2^-1 r_2|, lambda_1 =
                   1 - lambda_2 >= 0, |L_1^-1 (x~ - r_2)| <= lambda_1. *)
                FOR a := 0 TO NX - 1 DO
                    s := 0.0;
                    FOR j := 0 TO NX - 1 DO
                        s := s + el_w[a, j] * vv[j];
                    END_FOR;
                    r[1, a] := s;
                END_FOR;
                s := 0.0;
                FOR a := 0 TO NX - 1 DO
                    v := 0.0;
                    FOR j := 0 TO NX - 1 DO
                        v := v + el_l_inv[1, a, j] * r[1, j];
                    END_FOR;
                    s := s + v * v;
                END_FOR;
                sv := s;
                (* lambda[1] := the square root of sv (the C's icgen_sqrt). *)
                IF NOT (sv > 0.0) OR NOT ((sv - sv) = 0.0) THEN
                    IF sv = sv AND sv <= 0.0 THEN
                        sq := 0.0;
                    ELSE
                        sq := sv;
                    END_IF;
                ELSE
                    sc := 1.0;
                    FOR sk := 0 TO 16 DO
                        IF NOT (sv >= TWO_64) THEN
                            EXIT;
                        END_IF;
                        sv := sv * TWO_M64;
                        sc := sc * TWO_32;
                    END_FOR;
                    FOR sk := 0 TO 17 DO
                        IF NOT (sv < TWO_M64) THEN
                            EXIT;
                        END_IF;
                        sv := sv * TWO_64;
                        sc := sc * TWO_M32;
                    END_FOR;
                    FOR sk := 0 TO 32 DO
                        IF NOT (sv >= 4.0) THEN
                            EXIT;
                        END_IF;
                        sv := sv * 0.25;
                        sc := sc * 2.0;
                    END_FOR;
                    FOR sk := 0 TO 32 DO
                        IF NOT (sv < 1.0) THEN
                            EXIT;
                        END_IF;
                        sv := sv * 4.0;
                        sc := sc * 0.5;
                    END_FOR;
                    sy := 0.5185571295045823 + sv * (0.5260112405011804 + sv * (-0.03954130180070492));
                    FOR sk := 0 TO 2 DO
                        sy := 0.5 * (sy + sv / sy);
                    END_FOR;
                    sq := sy * sc;
                END_IF;
                lambda[1] := sq;
                lambda[0] := 1.0 - lambda[1];
                FOR a := 0 TO NX - 1 DO
                    r[0, a] := xs[a] - r[1, a];
                END_FOR;
                s := 0.0;
                FOR a := 0 TO NX - 1 DO
                    v := 0.0;
                    FOR j := 0 TO NX - 1 DO
                        v := v + el_l_inv[0, a, j] * r[0, j];
                    END_FOR;
                    s := s + v * v;
                END_FOR;
                sv := s;
                (* gv := the square root of sv (the C's icgen_sqrt). *)
                IF NOT (sv > 0.0) OR NOT ((sv - sv) = 0.0) THEN
                    IF sv = sv AND sv <= 0.0 THEN
                        sq := 0.0;
                    ELSE
                        sq := sv;
                    END_IF;
                ELSE
                    sc := 1.0;
                    FOR sk := 0 TO 16 DO
                        IF NOT (sv >= TWO_64) THEN
                            EXIT;
                        END_IF;
                        sv := sv * TWO_M64;
                        sc := sc * TWO_32;
                    END_FOR;
                    FOR sk := 0 TO 17 DO
                        IF NOT (sv < TWO_M64) THEN
                            EXIT;
                        END_IF;
                        sv := sv * TWO_64;
                        sc := sc * TWO_M32;
                    END_FOR;
                    FOR sk := 0 TO 32 DO
                        IF NOT (sv >= 4.0) THEN
                            EXIT;
                        END_IF;
                        sv := sv * 0.25;
                        sc := sc * 2.0;
                    END_FOR;
                    FOR sk := 0 TO 32 DO
                        IF NOT (sv < 1.0) THEN
                            EXIT;
                        END_IF;
                        sv := sv * 4.0;
                        sc := sc * 0.5;
                    END_FOR;
                    sy := 0.5185571295045823 + sv * (0.5260112405011804 + sv * (-0.03954130180070492));
                    FOR sk := 0 TO 2 DO
                        sy := 0.5 * (sy + sv / sy);
                    END_FOR;
                    sq := sy * sc;
                END_IF;
                gv := sq;
                IF lambda[0] >= 0.0 AND gv <= lambda[0] THEN
                    run_result := EL_SOLVED;
                    finished := TRUE;
                    EXIT;
                END_IF;
                IF pass = 1 THEN
                    (* At the root to rounding, but the exact test fails: try past it. *)
                    delta := 0.0;
                ELSIF pad_now < PAD_MAX THEN
                    pad_now := pad_now * PAD_GROWTH;
                END_IF;
            END_IF;
        END_FOR;
        IF finished THEN
            EXIT;
        END_IF;
        lam := lam + delta;
    END_FOR;
    IF NOT finished THEN
        (* The step cap. *)
        steps := MAX_STEPS;
        run_result := EL_FAILED;
    END_IF;
END_IF;

(* The outcome of the decomposition (the C's icgen_el_evaluate after its call). *)
IF do_barrier THEN
    IF run_result = EL_SOLVED THEN
        do_input := TRUE;
        status := STATUS_IN_DOMAIN;
    ELSIF run_result = EL_INFEASIBLE THEN
        do_outside := TRUE;
        status := STATUS_OUT_OF_DOMAIN;
    ELSE
        (* The fallback: the first controller j with x~ in E(P_j) alone. *)
        found := FALSE;
        FOR ctl := 0 TO N_CONTROLLERS - 1 DO
            s := 0.0;
            FOR a := 0 TO NX - 1 DO
                v := 0.0;
                FOR j := 0 TO NX - 1 DO
                    v := v + el_l_inv[ctl, a, j] * xs[j];
                END_FOR;
                s := s + v * v;
            END_FOR;
            sv := s;
            (* gv := the square root of sv (the C's icgen_sqrt). *)
            IF NOT (sv > 0.0) OR NOT ((sv - sv) = 0.0) THEN
                IF sv = sv AND sv <= 0.0 THEN
                    sq := 0.0;
                ELSE
                    sq := sv;
                END_IF;
            ELSE
                sc := 1.0;
                FOR sk := 0 TO 16 DO
                    IF NOT (sv >= TWO_64) THEN
                        EXIT;
                    END_IF;
                    sv := sv * TWO_M64;
                    sc := sc * TWO_32;
                END_FOR;
                FOR sk := 0 TO 17 DO
                    IF NOT (sv < TWO_M64) THEN
                        EXIT;
                    END_IF;
                    sv := sv * TWO_64;
                    sc := sc * TWO_M32;
                END_FOR;
                FOR sk := 0 TO 32 DO
                    IF NOT (sv >= 4.0) THEN
                        EXIT;
                    END_IF;
                    sv := sv * 0.25;
                    sc := sc * 2.0;
                END_FOR;
                FOR sk := 0 TO 32 DO
                    IF NOT (sv < 1.0) THEN
                        EXIT;
                    END_IF;
                    sv := sv * 4.0;
                    sc := sc * 0.5;
                END_FOR;
                sy := 0.5185571295045823 + sv * (0.5260112405011804 + sv * (-0.03954130180070492));
                FOR sk := 0 TO 2 DO
                    sy := 0.5 * (sy + sv / sy);
                END_FOR;
                sq := sy * sc;
            END_IF;
            gv := sq;
            IF gv <= 1.0 THEN
                alone_j := ctl;
                found := TRUE;
                EXIT;
            END_IF;
        END_FOR;
        IF found THEN
            do_alone := TRUE;
            do_input := TRUE;
            status := STATUS_SOLVER_FALLBACK;
        ELSE
            do_outside := TRUE;
            status := STATUS_SOLVER_FALLBACK_INPUT_ONLY;
        END_IF;
    END_IF;
END_IF;

(* Outside the hull (and status 4): the safe input, or the last controller alone. *)
IF do_outside THEN
    IF OUT_OF_DOMAIN_SAFE THEN
        FOR k := 0 TO N_CONTROLLERS - 1 DO
            lambda[k] := 0.0;
        END_FOR;
        FOR k := 0 TO NU - 1 DO
            u[k] := safe_input[k];
        END_FOR;
    ELSE
        alone_j := N_CONTROLLERS - 1;
        do_alone := TRUE;
        do_input := TRUE;
    END_IF;
END_IF;

(* Controller alone_j alone at x~: lambda_j = 1, r_j = x~, the others 0. *)
IF do_alone THEN
    FOR i := 0 TO N_CONTROLLERS - 1 DO
        IF i = alone_j THEN
            lambda[i] := 1.0;
        ELSE
            lambda[i] := 0.0;
        END_IF;
        FOR a := 0 TO NX - 1 DO
            IF i = alone_j THEN
                r[i, a] := xs[a] + 0.0;
            ELSE
                r[i, a] := 0.0;
            END_IF;
        END_FOR;
    END_FOR;
END_IF;

(* The input (4.90) of the decomposition, clamped into U, in the user's units. *)
IF do_input THEN
    FOR i := 0 TO NU - 1 DO
        v := 0.0;
        FOR ctl := 0 TO N_CONTROLLERS - 1 DO
            kr := 0.0;
            FOR j := 0 TO NX - 1 DO
                kr := kr + gains[ctl, i, j] * r[ctl, j];
            END_FOR;
            IF saturated[ctl] <> 0 THEN
                lo := lambda[ctl] * u_lower[i];
                hi := lambda[ctl] * u_upper[i];
                IF kr < lo THEN
                    v := v + lo;
                ELSIF kr > hi THEN
                    v := v + hi;
                ELSE
                    v := v + kr;
                END_IF;
            ELSE
                v := v + kr;
            END_IF;
        END_FOR;
        IF v < u_lower[i] THEN
            v := u_lower[i];
        ELSIF v > u_upper[i] THEN
            v := u_upper[i];
        END_IF;
        u[i] := v;
    END_FOR;
    (* A polytopic U (linear controllers only): scaled radially towards the origin until
       every row of U holds (hi: the scale, lo: one row's quotient). *)
    hi := 1.0;
    FOR k := 0 TO N_U_ROWS - 1 DO
        s := 0.0;
        FOR i := 0 TO NU - 1 DO
            s := s + u_rows[k, i] * u[i];
        END_FOR;
        IF s > u_rhs[k] THEN
            lo := u_rhs[k] / s;
            IF lo < hi THEN
                hi := lo;
            END_IF;
        END_IF;
    END_FOR;
    FOR i := 0 TO NU - 1 DO
        IF hi < 1.0 THEN
            u[i] := u[i] * hi;
        END_IF;
        u[i] := u[i] * u_unit[i];
    END_FOR;
END_IF;
