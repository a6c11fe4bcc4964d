/*
 * Command-line driver of one emitted law, for the memory checkers (valgrind, ASan and
 * UBSan) and the instruction counts (callgrind). Not part of the emitted code.
 *
 * Compiled with -DDRIVER_HEADER='"<prefix>.h"' -DDRIVER_EVAL=<prefix>_eval
 * -DDRIVER_REAL=<prefix>_real -DDRIVER_NX=<PREFIX>_NX -DDRIVER_NU=<PREFIX>_NU.
 *
 * Reads states from stdin, one per line (DRIVER_NX numbers; "nan" and "inf" allowed),
 * and prints "status u_1 ... u_m" per state with 17 significant digits. With an argument
 * R > 0 it instead evaluates every state R times and prints only a checksum (the
 * per-call cost is the difference of two such runs).
 */
#include <stdio.h>
#include <stdlib.h>

#include DRIVER_HEADER

#define DRIVER_MAX_STATES 200000

static DRIVER_REAL states[DRIVER_MAX_STATES][DRIVER_NX];

int main(int argc, char **argv)
{
    long repeat = argc > 1 ? strtol(argv[1], NULL, 10) : 0;
    long n = 0;
    long i;
    long r;
    int j;
    double v;
    while (n < DRIVER_MAX_STATES) {
        for (j = 0; j < DRIVER_NX; ++j) {
            if (scanf("%lf", &v) != 1) {
                break;
            }
            states[n][j] = (DRIVER_REAL)v;
        }
        if (j < DRIVER_NX) {
            break;
        }
        ++n;
    }
    if (repeat > 0) {
        double checksum = 0.0;
        for (r = 0; r < repeat; ++r) {
            for (i = 0; i < n; ++i) {
                DRIVER_REAL u[DRIVER_NU];
                checksum += (double)DRIVER_EVAL(states[i], u) + (double)u[0];
            }
        }
        printf("%.17g\n", checksum);
        return 0;
    }
    for (i = 0; i < n; ++i) {
        DRIVER_REAL u[DRIVER_NU];
        const int status = DRIVER_EVAL(states[i], u);
        printf("%d", status);
        for (j = 0; j < DRIVER_NU; ++j) {
            printf(" %.17g", (double)u[j]);
        }
        printf("\n");
    }
    return 0;
}
