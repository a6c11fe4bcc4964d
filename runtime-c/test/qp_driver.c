/*
 * Command-line driver of one emitted implicit QP law (MPC or interpolation via QP), for
 * the memory checkers (valgrind, ASan and UBSan) and the instruction counts
 * (callgrind). Not part of the emitted code.
 *
 * Compiled with -DDRIVER_HEADER='"<prefix>.h"' -DDRIVER_EVAL=<prefix>_eval
 * -DDRIVER_INIT=<prefix>_workspace_init -DDRIVER_WORKSPACE=<prefix>_workspace
 * -DDRIVER_REAL=<prefix>_real -DDRIVER_NX=<PREFIX>_NX -DDRIVER_NU=<PREFIX>_NU.
 *
 * Reads states from stdin, one per line (DRIVER_NX numbers; "nan" and "inf" allowed); an
 * empty line starts a new sequence (the workspace is initialised again), so the states of
 * a sequence are warm-started from one another; a line "null" evaluates the next state
 * with a null workspace. Prints "status iterations u_1 ... u_m" per state with 17
 * significant digits (iterations 0 for a null workspace). With an argument R > 0 it
 * instead evaluates every sequence R times and prints only a checksum; with a second
 * argument "cold" every call starts from a freshly initialised workspace.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include DRIVER_HEADER

#define DRIVER_MAX_STATES 200000

static DRIVER_REAL states[DRIVER_MAX_STATES][DRIVER_NX];
static char starts[DRIVER_MAX_STATES];
static char nulls[DRIVER_MAX_STATES];

int main(int argc, char **argv)
{
    long repeat = argc > 1 ? strtol(argv[1], NULL, 10) : 0;
    int cold = argc > 2 && strcmp(argv[2], "cold") == 0;
    long n = 0;
    long i;
    long r;
    int j;
    int fresh = 1;
    int null_next = 0;
    char line[4096];
    static DRIVER_WORKSPACE ws;
    while (n < DRIVER_MAX_STATES && fgets(line, sizeof line, stdin) != NULL) {
        char *p = line;
        char *end;
        if (line[0] == '\n') {
            fresh = 1;
            continue;
        }
        if (strncmp(line, "null", 4) == 0) {
            null_next = 1;
            continue;
        }
        for (j = 0; j < DRIVER_NX; ++j) {
            const double v = strtod(p, &end);
            if (end == p) {
                break;
            }
            states[n][j] = (DRIVER_REAL)v;
            p = end;
        }
        if (j < DRIVER_NX) {
            continue;
        }
        starts[n] = (char)fresh;
        nulls[n] = (char)null_next;
        fresh = 0;
        null_next = 0;
        ++n;
    }
    DRIVER_INIT(&ws);
    if (repeat > 0) {
        double checksum = 0.0;
        for (r = 0; r < repeat; ++r) {
            for (i = 0; i < n; ++i) {
                DRIVER_REAL u[DRIVER_NU];
                if (cold || starts[i]) {
                    DRIVER_INIT(&ws);
                }
                checksum += (double)DRIVER_EVAL(states[i], u, &ws) + (double)u[0];
            }
        }
        printf("%.17g\n", checksum);
        return 0;
    }
    for (i = 0; i < n; ++i) {
        DRIVER_REAL u[DRIVER_NU];
        int status;
        unsigned iterations = 0u;
        if (starts[i]) {
            DRIVER_INIT(&ws);
        }
        if (nulls[i]) {
            status = DRIVER_EVAL(states[i], u, NULL);
        } else {
            status = DRIVER_EVAL(states[i], u, &ws);
            iterations = ws.iterations;
        }
        printf("%d %u", status, iterations);
        for (j = 0; j < DRIVER_NU; ++j) {
            printf(" %.17g", (double)u[j]);
        }
        printf("\n");
    }
    return 0;
}
