/*
 * Command-line driver of one emitted implicit (LP) law, for the memory checkers
 * (valgrind, ASan and UBSan) and the instruction counts (callgrind). Not part of the
 * emitted code.
 *
 * Compiled with -DDRIVER_HEADER='"<prefix>.h"' -DDRIVER_EVAL=<prefix>_eval_coefficient
 * -DDRIVER_INIT=<prefix>_workspace_init -DDRIVER_WORKSPACE=<prefix>_workspace
 * -DDRIVER_REAL=<prefix>_real -DDRIVER_NX=<PREFIX>_NX -DDRIVER_NU=<PREFIX>_NU.
 *
 * Reads states from stdin, one per line (DRIVER_NX numbers; "nan" and "inf" allowed); an
 * empty line starts a new sequence (the workspace is initialised again), so the states of
 * a sequence are warm-started from one another. Prints "status c pivots u_1 ... u_m" per
 * state with 17 significant digits. With an argument R > 0 it instead evaluates every
 * sequence R times and prints only a checksum (the per-call cost is the difference of two
 * such runs); with a second argument "cold" every call starts from the cold basis.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include DRIVER_HEADER

#define DRIVER_MAX_STATES 200000

static DRIVER_REAL states[DRIVER_MAX_STATES][DRIVER_NX];
static char starts[DRIVER_MAX_STATES];

int main(int argc, char **argv)
{
    long repeat = argc > 1 ? strtol(argv[1], NULL, 10) : 0;
    int cold = argc > 2 && strcmp(argv[2], "cold") == 0;
    long n = 0;
    long i;
    long r;
    int j;
    int fresh = 1;
    char line[4096];
    DRIVER_WORKSPACE ws;
    while (n < DRIVER_MAX_STATES && fgets(line, sizeof line, stdin) != NULL) {
        char *p = line;
        char *end;
        if (line[0] == '\n') {
            fresh = 1;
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
        fresh = 0;
        ++n;
    }
    DRIVER_INIT(&ws);
    if (repeat > 0) {
        double checksum = 0.0;
        for (r = 0; r < repeat; ++r) {
            for (i = 0; i < n; ++i) {
                DRIVER_REAL u[DRIVER_NU];
                DRIVER_REAL c;
                if (cold || starts[i]) {
                    DRIVER_INIT(&ws);
                }
                checksum += (double)DRIVER_EVAL(states[i], u, &c, &ws) + (double)u[0] + (double)c;
            }
        }
        printf("%.17g\n", checksum);
        return 0;
    }
    for (i = 0; i < n; ++i) {
        DRIVER_REAL u[DRIVER_NU];
        DRIVER_REAL c;
        int status;
        if (starts[i]) {
            DRIVER_INIT(&ws);
        }
        status = DRIVER_EVAL(states[i], u, &c, &ws);
        printf("%d %.17g %u", status, (double)c, ws.pivots);
        for (j = 0; j < DRIVER_NU; ++j) {
            printf(" %.17g", (double)u[j]);
        }
        printf("\n");
    }
    return 0;
}
