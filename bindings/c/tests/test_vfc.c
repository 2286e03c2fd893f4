/* The C API from C: a bad-input table where every entry gives a status and a
 * message, the teleoperation set driving the arm onto the table, and a cycle
 * that allocates nothing. Run from the repository's top folder. */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>

#include "vfc.h"

static int failures = 0;

/* The remote's thread: raises the table to 12 cm and switches the speed limits off. */
static void *console(void *remote) {
    vfc_status a = vfc_remote_set_parameter(remote, "height", "12 cm");
    vfc_status d = vfc_remote_set_parameter(remote, "hieght", "12 cm");
    vfc_status b = vfc_remote_activate(remote, "joint_speed", 0);
    vfc_status c = vfc_remote_activate(remote, "nonesuch", 1);
    vfc_remote_free(remote);
    return (void *)(intptr_t)(a == VFC_OK && b == VFC_OK && c == VFC_NAME && d == VFC_NAME ? 0 : 1);
}

#define CHECK(cond, ...)                                                   \
    do {                                                                   \
        if (!(cond)) {                                                     \
            failures++;                                                    \
            fprintf(stderr, "%s:%d: failed: %s: ", __FILE__, __LINE__, #cond); \
            fprintf(stderr, __VA_ARGS__);                                  \
            fprintf(stderr, "\n");                                         \
        }                                                                  \
    } while (0)

/* The call gave `want` and left a message containing `text`. */
static void expect(vfc_status got, vfc_status want, const char *text, const char *what) {
    CHECK(got == want, "%s: status %d, want %d (%s)", what, got, want, vfc_last_error());
    CHECK(strstr(vfc_last_error(), text) != NULL, "%s: message `%s` lacks `%s`", what,
          vfc_last_error(), text);
}

int main(void) {
    const double deg = 3.14159265358979323846 / 180.0;
    double q[7] = {0, 40 * deg, 0, -80 * deg, 0, 60 * deg, 0};
    double dq[7], pose[16], jac[42];
    vfc_robot *robot = NULL;
    vfc_controller *ctl = NULL;

    /* Bad input: null handles, missing files, wrong sizes, unknown names. */
    expect(vfc_robot_from_urdf(NULL, NULL, NULL, &robot), VFC_NULL, "path", "null path");
    expect(vfc_robot_from_urdf("no/such.urdf", NULL, NULL, &robot), VFC_VALUE, "no/such.urdf", "missing URDF");
    expect(vfc_robot_pose(NULL, q, 7, pose), VFC_NULL, "robot", "null robot");
    CHECK(vfc_robot_from_urdf("fixtures/robots/lbr7.urdf", NULL, NULL, &robot) == VFC_OK, "%s", vfc_last_error());
    CHECK(vfc_robot_dofs(robot) == 7, "dofs %zu", vfc_robot_dofs(robot));
    expect(vfc_robot_pose(robot, q, 3, pose), VFC_SIZE, "7 are expected", "short q");
    expect(vfc_robot_jacobian(robot, q, 7, jac, 41), VFC_SIZE, "42 are expected", "short jacobian");
    CHECK(vfc_robot_pose(robot, q, 7, pose) == VFC_OK, "%s", vfc_last_error());
    /* 0.34 m to the shoulder, links of 0.4 m at 40 and 120 deg, 0.226 m down. */
    CHECK(fabs(pose[11] - (0.34 + 0.4 * cos(40 * deg) + 0.4 * cos(120 * deg) - 0.226)) < 1e-12,
          "tip z %.9f", pose[11]);
    CHECK(vfc_robot_jacobian(robot, q, 7, jac, 42) == VFC_OK, "%s", vfc_last_error());
    vfc_robot *elbow = NULL;
    expect(vfc_robot_link(robot, "link9", &elbow), VFC_NAME, "link9", "unknown link");
    CHECK(vfc_robot_link(robot, "link4", &elbow) == VFC_OK && vfc_robot_dofs(elbow) == 4, "%s", vfc_last_error());
    double elbow_pose[16];
    CHECK(vfc_robot_pose(elbow, q, 4, elbow_pose) == VFC_OK, "%s", vfc_last_error());
    /* link4 sits at the elbow: 0.34 m up, then 0.4 m leaning 40 deg. */
    CHECK(fabs(elbow_pose[3] - 0.4 * sin(40 * deg)) < 1e-12 && fabs(elbow_pose[11] - (0.34 + 0.4 * cos(40 * deg))) < 1e-12,
          "elbow at %g %g", elbow_pose[3], elbow_pose[11]);
    vfc_robot_free(elbow);

    const char *frames[] = {"goal"};
    expect(vfc_controller_new(NULL, frames, 1, NULL, NULL, 0, &ctl), VFC_NULL, "robot", "null robot");
    const char *names[] = {"wrench"}, *kinds[] = {"pressure"};
    expect(vfc_controller_new(robot, frames, 1, names, kinds, 1, &ctl), VFC_VALUE, "kinds are", "bad sensor kind");
    CHECK(vfc_controller_new(robot, frames, 1, NULL, NULL, 0, &ctl) == VFC_OK, "%s", vfc_last_error());

    expect(vfc_load_str(ctl, "constraint c { plane nose normal (0, 0, 1) through (0, 0, 0); }", NULL),
           VFC_LOAD, "E0101", "broken .vf");
    CHECK(vfc_diagnostic_count(ctl) == 1, "%zu diagnostics", vfc_diagnostic_count(ctl));
    vfc_diagnostic_info d;
    CHECK(vfc_diagnostic(ctl, 0, &d) == VFC_OK && strcmp(d.code, "E0101") == 0 && d.line == 1,
          "diagnostic %s line %zu", d.code, d.line);
    CHECK(strstr(vfc_diagnostics_text(ctl), "unknown frame") != NULL, "%s", vfc_diagnostics_text(ctl));
    expect(vfc_diagnostic(ctl, 5, &d), VFC_SIZE, "no diagnostic 5", "diagnostic out of range");
    expect(vfc_load_file(ctl, "no/such/file.vf"), VFC_LOAD, "E0002", "missing .vf");
    CHECK(vfc_load_file(ctl, "examples/teleop_plane/teleop.vf") == VFC_OK, "%s", vfc_last_error());
    expect(vfc_set_parameter(ctl, "reach", "20 cm"), VFC_NAME, "reach", "unknown parameter");
    expect(vfc_activate(ctl, "tabel"), VFC_NAME, "tabel", "unknown fixture");
    expect(vfc_set_state(ctl, q, NULL, 6), VFC_SIZE, "7 are expected", "short state");
    expect(vfc_set_state(ctl, NULL, NULL, 7), VFC_NULL, "q is null", "null state");
    expect(vfc_set_frame(ctl, "gaol", pose, NULL, 0), VFC_NAME, "gaol", "unknown frame");
    double twice[16];
    for (int i = 0; i < 16; i++) twice[i] = 2 * pose[i];
    expect(vfc_set_frame(ctl, "goal", twice, NULL, 0), VFC_VALUE, "not a rotation", "non-rotation");
    expect(vfc_set_sensor(ctl, "wrench", q, 6), VFC_NAME, "wrench", "unknown sensor");
    expect(vfc_set_joints(ctl, q, NULL, 8), VFC_SIZE, "7 are expected", "long joints");
    double lo[7], hi[7], vel[7];
    CHECK(vfc_robot_limits(robot, lo, hi, vel, 7) == VFC_OK && fabs(hi[0] - 170 * deg) < 1e-6 && vel[6] > 0,
          "limits %g", hi[0]);
    expect(vfc_robot_limits(robot, lo, NULL, NULL, 7), VFC_NULL, "upper is null", "null limits");
    CHECK(vfc_cycle(NULL, dq, 7) == -VFC_NULL, "null controller cycle");
    CHECK(vfc_cycle(ctl, dq, 3) == -VFC_SIZE, "short dq");

    /* A NaN state refuses the cycle: hold still, and the message names the joint. */
    double bad[7];
    memcpy(bad, q, sizeof bad);
    bad[2] = NAN;
    CHECK(vfc_set_state(ctl, bad, NULL, 7) == VFC_OK, "%s", vfc_last_error());
    CHECK(vfc_set_frame(ctl, "goal", pose, NULL, 0) == VFC_OK, "%s", vfc_last_error());
    CHECK(vfc_cycle(ctl, dq, 7) == VFC_CYCLE_REFUSED, "NaN state");
    CHECK(strstr(vfc_last_error(), "a3") != NULL, "%s", vfc_last_error());
    CHECK(dq[0] == 0 && dq[6] == 0, "hold still");

    /* Teleoperation: a goal 50 cm below the start; the table stops the tip at 10 cm. */
    double goal[16];
    memcpy(goal, pose, sizeof goal);
    goal[11] -= 0.5;
    double lowest = 1e9;
    uint64_t allocated = 0;
    for (int k = 0; k < 400; k++) {
        uint64_t before = vfc_allocations();
        vfc_set_state(ctl, q, NULL, 7);
        vfc_set_frame(ctl, "goal", goal, NULL, 0);
        int outcome = vfc_cycle(ctl, dq, 7);
        if (k >= 10) allocated += vfc_allocations() - before;
        CHECK(outcome == VFC_CYCLE_OPTIMAL, "cycle %d: %d (%s)", k, outcome, vfc_last_error());
        for (int i = 0; i < 7; i++) q[i] += dq[i];
        vfc_robot_pose(robot, q, 7, pose);
        if (pose[11] < lowest) lowest = pose[11];
    }
    CHECK(lowest >= 0.10 - 1e-6, "the tip went to %.6f m, below the 10 cm table", lowest);
    CHECK(fabs(pose[11] - 0.10) < 1e-4, "the tip ended at %.6f m", pose[11]);
    CHECK(allocated == 0, "%llu allocations in 390 cycles", (unsigned long long)allocated);

    /* From another thread, through a remote: applied at the next cycle. The
     * table becomes a runtime parameter (a fixture of the same name replaces it). */
    CHECK(vfc_load_str(ctl, "uses frame tip;\nparam height = 10 cm;\n"
                            "constraint table { plane tip normal (0, 0, 1) through (0, 0, height); }\n", NULL) == VFC_OK,
          "%s", vfc_last_error());
    vfc_remote *remote = NULL;
    CHECK(vfc_remote_new(ctl, &remote) == VFC_OK, "%s", vfc_last_error());
    pthread_t thread;
    void *verdict = NULL;
    pthread_create(&thread, NULL, console, remote);
    pthread_join(thread, &verdict);
    CHECK(verdict == NULL, "the remote's calls");
    /* The rows are first order in dq: a 2 cm step up lands within microns, and
     * the next cycles close the rest. */
    for (int k = 0; k < 5; k++) {
        vfc_set_state(ctl, q, NULL, 7);
        CHECK(vfc_cycle(ctl, dq, 7) == VFC_CYCLE_OPTIMAL, "after the remote: %s", vfc_last_error());
        for (int i = 0; i < 7; i++) q[i] += dq[i];
    }
    vfc_robot_pose(robot, q, 7, pose);
    CHECK(pose[11] >= 0.12 - 1e-9, "the raised table holds: tip at %.9f m", pose[11]);
    expect(vfc_remote_new(NULL, &remote), VFC_NULL, "controller", "null controller remote");

    /* Fixtures that cannot all hold: the ceiling at 5 cm is below the table at
     * 12 cm. Recovery, the default: a step that the joint limits allow, the
     * ceiling named among the fixtures relaxed, with its source. */
    CHECK(vfc_load_str(ctl, "uses frame tip;\nconstraint ceiling { plane tip normal (0, 0, -1) through (0, 0, 5 cm); }\n", "ceiling.vf") == VFC_OK,
          "%s", vfc_last_error());
    vfc_set_state(ctl, q, NULL, 7);
    CHECK(vfc_cycle(ctl, dq, 7) == VFC_CYCLE_RECOVERING, "table above the ceiling: recovering");
    int ceiling = 0;
    for (size_t i = 0; i < vfc_conflict_count(ctl); i++) {
        ceiling += strcmp(vfc_conflict(ctl, i), "ceiling") == 0;
    }
    CHECK(ceiling == 1, "relaxed: %zu, first %s", vfc_conflict_count(ctl), vfc_conflict(ctl, 0));
    CHECK(vfc_conflict(ctl, 99) == NULL, "out of range");
    /* The first recovering cycle built the levels' stages; the next allocates nothing. */
    vfc_set_state(ctl, q, NULL, 7);
    uint64_t before = vfc_allocations();
    CHECK(vfc_cycle(ctl, dq, 7) == VFC_CYCLE_RECOVERING, "still recovering");
    CHECK(vfc_allocations() - before == 0, "a recovering cycle made %llu allocations",
          (unsigned long long)(vfc_allocations() - before));
    /* (The remote deactivated joint_speed: the position limits bound the step.) */
    double largest = 0;
    for (int i = 0; i < 7; i++) {
        largest = fabs(dq[i]) > largest ? fabs(dq[i]) : largest;
        CHECK(q[i] + dq[i] >= lo[i] - 1e-9 && q[i] + dq[i] <= hi[i] + 1e-9, "joint %d leaves its limits", i);
    }
    CHECK(largest > 0, "the recovery step moves");
    vfc_violation_info v;
    int found = 0;
    for (size_t i = 0; i < vfc_violation_count(ctl); i++) {
        CHECK(vfc_violation(ctl, i, &v) == VFC_OK, "%s", vfc_last_error());
        if (strcmp(v.name, "ceiling") == 0) {
            found = 1;
            CHECK(strcmp(v.source, "ceiling.vf:2:12") == 0, "source %s", v.source);
            CHECK(strcmp(v.unit, "m") == 0 && v.worst_depth > 0.04 && v.relaxed_cycles == 2,
                  "depth %g %s, relaxed %llu", v.worst_depth, v.unit, (unsigned long long)v.relaxed_cycles);
            /* Relaxed cycles keep no rows, so none overshoots. */
            CHECK(v.overshoots == 0, "overshoots %llu", (unsigned long long)v.overshoots);
        }
    }
    CHECK(found, "the ceiling is among the violations");
    expect(vfc_violation(ctl, 99, &v), VFC_VALUE, "violation 99", "violation out of range");
    /* Hold still, on request: infeasible, dq = 0, the conflict named. */
    CHECK(vfc_set_on_conflict(ctl, VFC_HOLD_STILL) == VFC_OK, "%s", vfc_last_error());
    vfc_set_state(ctl, q, NULL, 7);
    CHECK(vfc_cycle(ctl, dq, 7) == VFC_CYCLE_INFEASIBLE, "hold still");
    for (int i = 0; i < 7; i++) CHECK(dq[i] == 0.0, "dq[%d] = %g", i, dq[i]);
    CHECK(vfc_conflict_count(ctl) >= 2, "conflicts: %zu", vfc_conflict_count(ctl));
    expect(vfc_set_on_conflict(ctl, 7), VFC_VALUE, "policy 7", "bad policy");
    CHECK(vfc_set_priority(ctl, "ceiling", 2) == VFC_OK, "%s", vfc_last_error());
    expect(vfc_set_priority(ctl, "ceiling", 300), VFC_VALUE, "priority 300", "bad level");
    expect(vfc_set_priority(ctl, "roof", 2), VFC_NAME, "roof", "unknown fixture");

    vfc_controller_free(ctl);
    vfc_robot_free(robot);
    vfc_controller_free(NULL);
    vfc_robot_free(NULL);
    if (failures == 0) printf("c api: 1 passed, 0 failed\n");
    else printf("c api: 0 passed, 1 failed (%d checks)\n", failures);
    return failures != 0;
}
