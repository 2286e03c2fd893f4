/* The per-cycle cost of the state write and vfc_cycle through the C API, for
 * the 7-joint teleoperation set of `vfc bench`'s controller-teleop7 (follow
 * 6 rows, absolute joint limits, a plane at z = -2 cm with one slack of cost 1
 * and limit 1 cm): 1000 random instances (q within the limits, a random tip
 * pose and Jacobian, a goal within 10 cm and 0.1 rad), each cycle writing the
 * joints, the tip (pose and Jacobian) and the goal, then cycling. Prints the
 * median and p99 in µs. Run from the repository's top folder. */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "vfc.h"

#define N 7
#define INSTANCES 1000
#define CYCLES 100000

static unsigned long long state = 13;
static double uniform(double lo, double hi) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * (double)(state >> 11) / 9007199254740992.0;
}

/* A rotation about a random axis by up to `size` rad, row-major into r[9]. */
static void rotation(double size, double *r) {
    double a[3] = {uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)};
    double n = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) + 1e-12, t = uniform(-size, size);
    double x = a[0] / n, y = a[1] / n, z = a[2] / n, c = cos(t), s = sin(t), k = 1 - c;
    double m[9] = {c + x * x * k, x * y * k - z * s, x * z * k + y * s, y * x * k + z * s, c + y * y * k,
                   y * z * k - x * s, z * x * k - y * s, z * y * k + x * s, c + z * z * k};
    for (int i = 0; i < 9; i++) r[i] = m[i];
}

static void pose_of(const double *r, const double *p, double *pose) {
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) pose[4 * i + j] = r[3 * i + j];
        pose[4 * i + 3] = p[i];
    }
    pose[12] = pose[13] = pose[14] = 0;
    pose[15] = 1;
}

static int by_value(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(void) {
    vfc_robot *robot;
    vfc_controller *ctl;
    const char *frames[] = {"goal"};
    if (vfc_robot_from_urdf("fixtures/robots/lbr7.urdf", NULL, NULL, &robot) != VFC_OK ||
        vfc_controller_new(robot, frames, 1, NULL, NULL, 0, &ctl) != VFC_OK ||
        vfc_load_str(ctl,
                     "uses frame tip, goal;\n"
                     "objective follow { follow tip -> goal; }\n"
                     "constraint limits { joint_limits all absolute; }\n"
                     "constraint plane { plane tip normal (0, 0, 1) through (0, 0, -2 cm); soft cost 1 limit 1 cm; }\n",
                     NULL) != VFC_OK) {
        fprintf(stderr, "setup: %s\n", vfc_last_error());
        return 1;
    }
    double lower[N], upper[N];
    vfc_robot_limits(robot, lower, upper, NULL, N);
    static double q[INSTANCES][N], tip[INSTANCES][16], jac[INSTANCES][6 * N], goal[INSTANCES][16];
    for (int k = 0; k < INSTANCES; k++) {
        double r[9], g[9], p[3], gp[3];
        for (int i = 0; i < N; i++) q[k][i] = 0.9 * uniform(lower[i], upper[i]);
        for (int i = 0; i < 6 * N; i++) jac[k][i] = uniform(-1, 1);
        rotation(1.0, r);
        for (int i = 0; i < 3; i++) p[i] = uniform(-0.05, 0.05), gp[i] = p[i] + uniform(-0.1, 0.1);
        double d[9];
        rotation(0.1, d);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                g[3 * i + j] = d[3 * i] * r[j] + d[3 * i + 1] * r[3 + j] + d[3 * i + 2] * r[6 + j];
        pose_of(r, p, tip[k]);
        pose_of(g, gp, goal[k]);
    }
    double dq[N];
    static double times[CYCLES];
    int optimal = 0;
    for (int round = 0; round < 2; round++) { /* the first round warms up */
        for (int c = 0; c < CYCLES; c++) {
            int k = c % INSTANCES;
            struct timespec a, b;
            clock_gettime(CLOCK_MONOTONIC, &a);
            vfc_set_joints(ctl, q[k], NULL, N);
            vfc_set_frame(ctl, "tip", tip[k], jac[k], 6 * N);
            vfc_set_frame(ctl, "goal", goal[k], NULL, 0);
            int outcome = vfc_cycle(ctl, dq, N);
            clock_gettime(CLOCK_MONOTONIC, &b);
            times[c] = (b.tv_sec - a.tv_sec) * 1e6 + (b.tv_nsec - a.tv_nsec) / 1e3;
            optimal += round == 1 && outcome == VFC_CYCLE_OPTIMAL;
        }
    }
    qsort(times, CYCLES, sizeof times[0], by_value);
    printf("c-teleop7 (C API: state write + vfc_cycle)  median %.3f us  p99 %.3f us  optimal %.3f\n",
           times[CYCLES / 2], times[(int)ceil(0.99 * CYCLES) - 1], optimal / (double)CYCLES);
    vfc_controller_free(ctl);
    vfc_robot_free(robot);
    return 0;
}
