(*
 * icgen runtime LP kernel, IEC 61131-3 Structured Text: the implicit vertex control law
 * (law.kind = "vertex", law.explicit = false, Sect. 3.4). Vertex control at x is vertex
 * control's LP (3.46) at x over the stored vertices of C_N, solved by the primal simplex
 * method of runtime-st/icgen_lp_vertex.st (the piece that is also the vertex outer
 * controller of runtime-st/icgen_lp.st), which the generator puts in place of the
 * comment line "icgen: the outer controller" below; this file adds the domain check, the
 * units, the statuses and the fallback. The statements of the function block body: no
 * recursion, no pointers, no dynamic memory, no library calls; every FOR loop ends at a
 * constant.
 *
 * Written once by hand and copied verbatim into every emitted <prefix>.st of an implicit
 * vertex control law. It is runtime-c/icgen_lp_vertex_law.c step by step, with the same
 * operations in the same order (see that file for the steps, the statuses and the
 * fallback), so that the ST and the C give the same bits. Four differences, none of
 * which changes a decision or a number:
 *   - the workspace (vertex control's warm-start basis) is the function block's own
 *     variable vertex_basis, kept in the instance between calls; the input
 *     cold_start = TRUE resets it to vx_cold_basis first (the C's
 *     <prefix>_workspace_init). The ST is the C called with a workspace; it has no
 *     null workspace;
 *   - ST has no functions inside a function block, so the C's calls of icgen_vx_law_run
 *     (the warm run from the workspace's basis and, after its failure, the run from the
 *     cold basis that failure left there) and, outside the domain, its one call of
 *     icgen_vx_control are the passes of one loop over the piece;
 *   - the gauge sum beta* is summed from the multipliers vlam of the optimal basis that
 *     the piece's last iteration computed; the C factorises that basis once more and
 *     solves for the same multipliers again, the same operations on the same numbers;
 *   - outside the domain (with the clamp policy) the piece runs from the cold basis
 *     without a restart after a bad start (outer_warm = FALSE); the C restarts from the
 *     cold basis, which repeats the same run.
 *
 * The function block provides (REAL_T is LREAL: implicit laws are emitted in double):
 *   VAR_INPUT  x : ARRAY[0..NX - 1] OF REAL_T (or, for an input-output plant, a VAR
 *              computed from the history); cold_start : BOOL
 *   VAR_OUTPUT u : ARRAY[0..NU - 1] OF REAL_T; c : REAL_T (the gauge); status : INT;
 *              pivots : DINT (the pivots of vertex control's LP this call)
 *   VAR        vertex_basis : ARRAY[0..NX - 1] OF DINT, initialised to vx_cold_basis
 *              (the workspace); vertex_pivots : DINT (the piece's count)
 *   VAR CONSTANT
 *     STATUS_IN_DOMAIN (0), STATUS_OUT_OF_DOMAIN (1), STATUS_NOT_FINITE (2),
 *     STATUS_SOLVER_FALLBACK (3) : INT
 *     NX, NU, N_DOMAIN, N_U_ROWS (0 for a box U) : DINT; U_TOL : REAL_T;
 *     OUT_OF_DOMAIN_SAFE : BOOL
 *     vx_domain[N_DOMAIN, NX + 1] (the rows (F_i, -g_i) / |(F_i, -g_i)| of C_N),
 *     vx_domain_slack[N_DOMAIN], box_lower[NX], box_upper[NX], x_unit_inv[NX],
 *     u_unit[NU], u_lower[NU], u_upper[NU] (the box U, or a polytopic U's bounding
 *     box), u_rows[N_U_ROWS, NU], u_rhs[N_U_ROWS] (a polytopic U's rows, normalised,
 *     unit norm; one unused row of zeros for a box U), safe_input[NU] (user units)
 *   VAR (work variables)
 *     i, j, k, p, swap : DINT; s, v, t, best, l, worst, coefficient : REAL_T
 *     not_finite, in_dom, bad, singular, better : BOOL; xs[NX] : REAL_T
 *     pass : DINT; run_outer, outer_warm, outer_ok : BOOL;
 *     ro[NX], uo[NU] : REAL_T
 *   and the piece's own (listed in its header).
 *
 * Non-finite test: v - v is 0 for every finite v, NaN for NaN and both infinities.
 * AND and OR evaluate both operands in IEC 61131-3: no condition below relies on
 * short-circuit evaluation.
 *)
not_finite := FALSE;
FOR i := 0 TO NX - 1 DO
    IF NOT ((x[i] - x[i]) = 0.0) THEN
        not_finite := TRUE;
    END_IF;
END_FOR;
c := 1.0;
outer_ok := FALSE;
IF not_finite THEN
    (* The safe input, the workspace untouched. *)
    status := STATUS_NOT_FINITE;
ELSE
    FOR i := 0 TO NX - 1 DO
        xs[i] := x[i] * x_unit_inv[i];
    END_FOR;
    (* The box first, so that the rows only meet bounded states. *)
    in_dom := TRUE;
    FOR i := 0 TO NX - 1 DO
        IF NOT (xs[i] >= box_lower[i] AND xs[i] <= box_upper[i]) THEN
            in_dom := FALSE;
        END_IF;
    END_FOR;
    IF in_dom THEN
        FOR i := 0 TO N_DOMAIN - 1 DO
            s := 0.0;
            FOR j := 0 TO NX - 1 DO
                s := s + vx_domain[i, j] * xs[j];
            END_FOR;
            v := s + vx_domain[i, NX];
            IF NOT (v <= vx_domain_slack[i]) THEN
                in_dom := FALSE;
                EXIT;
            END_IF;
        END_FOR;
    END_IF;
    IF in_dom THEN
        status := STATUS_IN_DOMAIN;
    ELSE
        status := STATUS_OUT_OF_DOMAIN;
    END_IF;
END_IF;

(* Vertex control's LP (3.46) at x~, at most twice: in the domain on pass 1 from the
   workspace's basis (with the piece's restart from the cold basis after a bad start),
   and should that fail on pass 2 from the cold basis the failure left in the
   workspace; outside the domain with the clamp policy once, from the cold basis, the
   workspace left as it is. Pass 1 also resets the pivot count and applies cold_start,
   whether the piece runs or not. *)
FOR pass := 1 TO 2 DO
    run_outer := FALSE;
    outer_warm := FALSE;
    IF status = STATUS_IN_DOMAIN AND (pass = 1 OR NOT outer_ok) THEN
        run_outer := TRUE;
        outer_warm := TRUE;
    ELSIF status = STATUS_OUT_OF_DOMAIN AND NOT OUT_OF_DOMAIN_SAFE AND pass = 1 THEN
        run_outer := TRUE;
    END_IF;
    IF run_outer THEN
        FOR j := 0 TO NX - 1 DO
            ro[j] := xs[j];
        END_FOR;
    END_IF;
(* icgen: the outer controller *)
END_FOR;
pivots := vertex_pivots;

(* The gauge, then u~ clamped into the box U (a polytopic U: its bounding box) and
   checked against the rows of a polytopic U (the C's icgen_vx_user_output). *)
bad := NOT outer_ok;
IF outer_ok THEN
    coefficient := 0.0;
    FOR k := 0 TO NX - 1 DO
        IF vlam[k] > 0.0 THEN
            coefficient := coefficient + vlam[k];
        END_IF;
    END_FOR;
    FOR i := 0 TO NU - 1 DO
        IF uo[i] < u_lower[i] THEN
            uo[i] := u_lower[i];
        ELSIF uo[i] > u_upper[i] THEN
            uo[i] := u_upper[i];
        END_IF;
    END_FOR;
    FOR i := 0 TO N_U_ROWS - 1 DO
        s := 0.0;
        FOR j := 0 TO NU - 1 DO
            s := s + u_rows[i, j] * uo[j];
        END_FOR;
        IF NOT (s - u_rhs[i] <= U_TOL) THEN
            bad := TRUE;
            EXIT;
        END_IF;
    END_FOR;
END_IF;
IF bad THEN
    (* NaN, the safe policy outside the domain, or vertex control failed (in the domain:
       status 3, the workspace at the cold basis). *)
    FOR i := 0 TO NU - 1 DO
        u[i] := safe_input[i];
    END_FOR;
    IF status = STATUS_IN_DOMAIN THEN
        status := STATUS_SOLVER_FALLBACK;
    END_IF;
ELSE
    FOR i := 0 TO NU - 1 DO
        u[i] := uo[i] * u_unit[i];
    END_FOR;
    IF status = STATUS_IN_DOMAIN THEN
        c := coefficient;
    END_IF;
END_IF;
