(*
 * icgen runtime kernel, IEC 61131-3 Structured Text: evaluation of an explicit
 * piecewise-affine law by binary-tree point location. The statements of the
 * function block body: no recursion, no pointers, no dynamic memory, no library
 * calls; every FOR loop runs between constants.
 *
 * Written once by hand and copied verbatim into every emitted <prefix>.st, as the
 * body of FUNCTION_BLOCK <prefix>. It is the same algorithm, with the same operations
 * in the same order, as runtime-c/icgen_kernel.c, so that the ST and the C give the
 * same bits.
 *
 * The function block provides (REAL_T below is LREAL, or REAL with
 * codegen.real = "float"; the integer tables are USINT, UINT or UDINT):
 *   x : ARRAY[0..NX - 1] OF REAL_T    the state: VAR_INPUT, or for an input-output
 *                            plant a VAR the function block computes from its history
 *   VAR_OUTPUT status : INT                              STATUS_* below
 *   VAR CONSTANT
 *     STATUS_IN_DOMAIN (0), STATUS_OUT_OF_DOMAIN (1), STATUS_NOT_FINITE (2) : INT
 *     NX, NU, NOUT : DINT    state and input dimensions; rows of every affine law
 *                            (NU, or NU + 1 when the last row is c*: NOUT)
 *     COEFFICIENT_MAX : REAL_T   the coefficient of the outer controller alone
 *     N_INTERNAL, ROOT, DEPTH : DINT   internal nodes (0: a single piece), root code,
 *                            longest root-to-leaf path
 *     MAX_LEAF_ROWS : DINT   the most domain rows one leaf tests (0: none ever)
 *     U_IS_BOX : BOOL        TRUE: U is u_lower <= u <= u_upper; FALSE: U is
 *                            u_a u <= u_b (N_U rows, u_b > 0)
 *     N_U : DINT             rows of u_a
 *     OUT_OF_DOMAIN_SAFE : BOOL   TRUE: a state outside the domain gets safe_input;
 *                            FALSE: the law of the leaf it reaches, brought into U
 *     hyperplane_a[h, j], hyperplane_b[h]      the tested hyperplanes
 *     node_hyperplane[n], node_left[n], node_right[n]   per internal node; a child
 *                            code below N_INTERNAL is a node, code c >= N_INTERNAL is
 *                            leaf c - N_INTERNAL
 *     leaf_law[l]            per leaf: its law
 *     leaf_rows_begin[l], leaf_rows[k]   per leaf l: the domain rows
 *                            leaf_rows[begin[l] .. begin[l + 1] - 1] it tests
 *     law_f[k, i, j], law_g[k, i], law_x0[k, j]   out = g + F (x - x0)
 *     box_lower[j], box_upper[j]   the domain's bounding box (with the slack)
 *     domain_a[r, j], domain_b[r]  the domain rows (with the slack)
 *     u_lower[i], u_upper[i] or u_a[r, i], u_b[r]; safe_input[i]
 *     (ST has no empty arrays: a table the law does not use holds one entry that
 *     is never read.)
 *   VAR (work variables, not kept between calls)
 *     i, j, k, r, h, node, leaf, law, level, first, last : DINT
 *     s, q, scale : REAL_T;  inside, safe : BOOL
 *     dx : ARRAY[0..NX - 1] OF REAL_T;  out : ARRAY[0..NU] OF REAL_T
 *     (out has NU + 1 entries even without a coefficient row, so that out[NU] is
 *     always a valid index)
 *
 * It leaves status and out[0 .. NOUT - 1] (the inputs, then c* when NOUT > NU).
 *
 * Tie rule (identical in the generator, the C and the Rust kernels): a node with
 * hyperplane (a, b) sends x left when a.x <= b, right otherwise.
 *
 * Non-finite test: v - v is 0 for every finite v, NaN for NaN and both infinities,
 * and NaN = 0 is FALSE (IEEE 754 arithmetic, which CODESYS and TwinCAT use on their
 * targets; do not enable floating-point exceptions for this POU). AND and OR
 * evaluate both operands in IEC 61131-3, so no condition below relies on
 * short-circuit evaluation.
 *)
status := STATUS_IN_DOMAIN;
safe := FALSE;
inside := TRUE;
FOR i := 0 TO NX - 1 DO
    IF NOT ((x[i] - x[i]) = 0.0) THEN
        safe := TRUE;
        status := STATUS_NOT_FINITE;
    END_IF;
END_FOR;

IF NOT safe THEN
    (* The bounding box before the walk. *)
    FOR i := 0 TO NX - 1 DO
        IF x[i] < box_lower[i] OR x[i] > box_upper[i] THEN
            inside := FALSE;
            EXIT;
        END_IF;
    END_FOR;

    (* The tree walk: at most DEPTH tests. *)
    node := ROOT;
    FOR level := 1 TO DEPTH DO
        IF node < N_INTERNAL THEN
            h := node_hyperplane[node];
            s := 0.0;
            FOR j := 0 TO NX - 1 DO
                s := s + hyperplane_a[h, j] * x[j];
            END_FOR;
            IF s <= hyperplane_b[h] THEN
                node := node_left[node];
            ELSE
                node := node_right[node];
            END_IF;
        END_IF;
    END_FOR;
    IF node < N_INTERNAL THEN
        (* Unreachable: every path ends at a leaf within DEPTH tests. Kept so that
           corrupted tables cannot make the kernel read out of bounds. *)
        safe := TRUE;
        status := STATUS_OUT_OF_DOMAIN;
    END_IF;
END_IF;

IF NOT safe THEN
    leaf := node - N_INTERNAL;
    (* The domain rows the reached leaf's cell extends beyond; the others hold on the
       whole cell. *)
    IF inside AND MAX_LEAF_ROWS > 0 THEN
        first := leaf_rows_begin[leaf];
        last := leaf_rows_begin[leaf + 1];
        FOR k := 0 TO MAX_LEAF_ROWS - 1 DO
            IF first + k >= last THEN
                EXIT;
            END_IF;
            r := leaf_rows[first + k];
            s := 0.0;
            FOR j := 0 TO NX - 1 DO
                s := s + domain_a[r, j] * x[j];
            END_FOR;
            IF s > domain_b[r] THEN
                inside := FALSE;
                EXIT;
            END_IF;
        END_FOR;
    END_IF;
    IF OUT_OF_DOMAIN_SAFE AND NOT inside THEN
        safe := TRUE;
        status := STATUS_OUT_OF_DOMAIN;
    END_IF;
END_IF;

IF NOT safe THEN
    law := leaf_law[leaf];
    FOR j := 0 TO NX - 1 DO
        dx[j] := x[j] - law_x0[law, j];
    END_FOR;
    FOR i := 0 TO NOUT - 1 DO
        s := 0.0;
        FOR j := 0 TO NX - 1 DO
            s := s + law_f[law, i, j] * dx[j];
        END_FOR;
        out[i] := law_g[law, i] + s;
    END_FOR;
    FOR i := 0 TO NOUT - 1 DO
        IF NOT ((out[i] - out[i]) = 0.0) THEN
            (* A finite state so far outside the domain that the affine law
               overflows: the safe input, so that every output of every status is
               finite. *)
            safe := TRUE;
        END_IF;
    END_FOR;
    IF safe THEN
        status := STATUS_OUT_OF_DOMAIN;
    END_IF;
END_IF;

IF NOT safe THEN
    (* Into U: a last safety net inside the domain, the documented fallback outside.
       A box is clamped per channel; a polytope is scaled radially towards the
       origin, which lies inside U. *)
    IF U_IS_BOX THEN
        FOR i := 0 TO NU - 1 DO
            IF out[i] < u_lower[i] THEN
                out[i] := u_lower[i];
            ELSIF out[i] > u_upper[i] THEN
                out[i] := u_upper[i];
            END_IF;
        END_FOR;
    ELSE
        scale := 1.0;
        FOR r := 0 TO N_U - 1 DO
            s := 0.0;
            FOR i := 0 TO NU - 1 DO
                s := s + u_a[r, i] * out[i];
            END_FOR;
            IF s > u_b[r] THEN
                q := u_b[r] / s;
                IF q < scale THEN
                    scale := q;
                END_IF;
            END_IF;
        END_FOR;
        IF scale < 1.0 THEN
            FOR i := 0 TO NU - 1 DO
                out[i] := out[i] * scale;
            END_FOR;
        END_IF;
    END_IF;
    IF NOUT > NU THEN
        (* c* lies in [0, COEFFICIENT_MAX] on the domain (up to rounding); outside
           it the outer controller is in charge. *)
        IF NOT inside OR out[NU] > COEFFICIENT_MAX THEN
            out[NU] := COEFFICIENT_MAX;
        ELSIF out[NU] < 0.0 THEN
            out[NU] := 0.0;
        END_IF;
    END_IF;
    IF inside THEN
        status := STATUS_IN_DOMAIN;
    ELSE
        status := STATUS_OUT_OF_DOMAIN;
    END_IF;
END_IF;

IF safe THEN
    (* A non-finite state, or the safe policy: the safe input, and the coefficient
       of the outer controller alone. *)
    FOR i := 0 TO NU - 1 DO
        out[i] := safe_input[i];
    END_FOR;
    out[NU] := COEFFICIENT_MAX;
END_IF;
