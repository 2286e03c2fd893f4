/* vfc: virtual fixtures for robot control, the C API.
 *
 * Written by hand from bindings/c/src/lib.rs; a test (bindings/c/tests/header.rs)
 * fails when a function of one is missing from the other.
 *
 * Conventions
 * - Handles are opaque: make them with vfc_robot_from_urdf / vfc_controller_new,
 *   free them with vfc_robot_free / vfc_controller_free (null is ignored).
 * - Every array comes with its length. Matrices are row-major: a pose is 16
 *   doubles (4 x 4 homogeneous transform in the robot's base frame), a
 *   Jacobian 6 x n doubles (rows: linear velocity of the origin, then angular
 *   velocity, in base coordinates). SI units: m, rad, s, N.
 * - Calls return a vfc_status (VFC_OK = 0). On failure, vfc_last_error() gives
 *   the message, kept per thread until that thread's next failing call.
 *   Null pointers, wrong lengths, non-UTF-8 text and unknown names are
 *   statuses; a panic inside vfc becomes VFC_PANIC, never an unwind into C.
 * - Thread safety: a robot or controller handle is used by one thread at a
 *   time (vfc_set_parameter and vfc_activate included: they act on the
 *   controller's thread). From another thread, use a vfc_remote: its calls
 *   queue the change for the controller's next cycle, without locking it.
 *   vfc_last_error is per thread.
 * - vfc_set_state, vfc_set_frame, vfc_set_sensor and vfc_cycle allocate
 *   nothing once the fixture set has its shape (vfc_allocations counts).
 */
#ifndef VFC_H
#define VFC_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum vfc_status {
    VFC_OK = 0,    /* done */
    VFC_NULL = 1,  /* a required pointer was null */
    VFC_SIZE = 2,  /* an array of the wrong length */
    VFC_NAME = 3,  /* an unknown frame, sensor, fixture or parameter */
    VFC_LOAD = 4,  /* a .vf file or text did not load; nothing changed */
    VFC_VALUE = 5, /* a value not accepted (bad URDF, rejected parameter, ...) */
    VFC_PANIC = 6  /* vfc panicked: free the handle */
} vfc_status;

/* What vfc_cycle returns when the call itself was valid (a bad call returns
 * minus its vfc_status). dq is zero unless the cycle is optimal or recovering. */
#define VFC_CYCLE_OPTIMAL 0    /* dq is the command */
#define VFC_CYCLE_INFEASIBLE 1 /* the fixtures cannot all hold (VFC_HOLD_STILL): vfc_conflict names them */
#define VFC_CYCLE_REFUSED 2    /* the state failed the safety check: vfc_last_error says which entry */
#define VFC_CYCLE_UNSOLVED 3   /* iteration limit or numerical trouble */
#define VFC_CYCLE_RECOVERING 4 /* the fixtures cannot all hold: dq is the step back of the priority
                                  levels (joint limits, then constraints, then objectives);
                                  vfc_conflict names the fixtures relaxed */

/* vfc_set_on_conflict's policies. */
#define VFC_RECOVER 0    /* relax by the priority levels: VFC_CYCLE_RECOVERING (the default) */
#define VFC_HOLD_STILL 1 /* hold still: VFC_CYCLE_INFEASIBLE, dq = 0 */

typedef struct VfcRobot vfc_robot;
typedef struct VfcController vfc_controller;

/* One diagnostic of the last load; its strings live until the next load or free. */
typedef struct vfc_diagnostic_info {
    const char *code;     /* stable code, such as "E0101" */
    const char *severity; /* "error" or "warning" */
    const char *message;
    const char *file;
    size_t line;   /* 1-based */
    size_t column; /* 1-based, in characters */
} vfc_diagnostic_info;

/* A fixture violated or relaxed since it was loaded (vfc_violation); its
 * strings live until the next vfc_violation call, load or free. */
typedef struct vfc_violation_info {
    const char *name;
    const char *source; /* "file:line:column" of the fixture, or "" */
    const char *unit;   /* of the depth: "m", "rad" or "1" */
    uint64_t first_cycle; /* cycles count from 1 */
    uint64_t last_cycle;
    uint64_t cycles;         /* cycles it was violated or relaxed in */
    uint64_t relaxed_cycles; /* of them, relaxed by the solve */
    double worst_depth;      /* how far outside, in unit */
    bool soft;               /* the worst depth was on a soft row */
    uint64_t overshoots;     /* cycles deeper than the step before allowed: the
                                motion left what the linearised rows kept */
} vfc_violation_info;

/* This thread's last error message ("" when none). */
const char *vfc_last_error(void);

/* Robots: a URDF chain from base (null: the root) to tip (null: the most actuated branch). */
vfc_status vfc_robot_from_urdf(const char *path, const char *base, const char *tip, vfc_robot **out);
/* The chain from robot's base to `link` of the same URDF, as a robot of its own:
 * the pose and Jacobian of any link (VFC_NAME for an unknown link). */
vfc_status vfc_robot_link(const vfc_robot *robot, const char *link, vfc_robot **out);
void vfc_robot_free(vfc_robot *robot);
size_t vfc_robot_dofs(const vfc_robot *robot);
/* Position limits lower/upper and speed limits velocity (may be null), n each. */
vfc_status vfc_robot_limits(vfc_robot *robot, double *lower, double *upper, double *velocity, size_t n);
/* The tip pose at q (n doubles) into pose (16 doubles, row-major). */
vfc_status vfc_robot_pose(vfc_robot *robot, const double *q, size_t n, double *pose);
/* The tip Jacobian at q into jacobian (len = 6 n doubles, row-major). */
vfc_status vfc_robot_jacobian(vfc_robot *robot, const double *q, size_t n, double *jacobian, size_t len);

/* Controllers: the registry holds the joint set "joints", the frame "tip" (from
 * the robot's kinematics), frames[0..nframes] and the sensors sensor_names[i] of
 * kind sensor_kinds[i] ("wrench", "force", "torque", "scalar", "vector[k]"). */
vfc_status vfc_controller_new(const vfc_robot *robot, const char *const *frames, size_t nframes,
                              const char *const *sensor_names, const char *const *sensor_kinds,
                              size_t nsensors, vfc_controller **out);
void vfc_controller_free(vfc_controller *controller);

/* Loading .vf files or text (all or nothing; path may be null for text). */
vfc_status vfc_load_file(vfc_controller *controller, const char *path);
vfc_status vfc_load_str(vfc_controller *controller, const char *source, const char *path);
size_t vfc_diagnostic_count(const vfc_controller *controller);
vfc_status vfc_diagnostic(const vfc_controller *controller, size_t i, vfc_diagnostic_info *out);
/* The last load's diagnostics as `vfc check` prints them. */
const char *vfc_diagnostics_text(const vfc_controller *controller);

/* Runtime parameters by name, as .vf values ("20 cm"); applied at the next cycle. */
vfc_status vfc_set_parameter(vfc_controller *controller, const char *name, const char *value);
vfc_status vfc_activate(vfc_controller *controller, const char *name);
vfc_status vfc_deactivate(vfc_controller *controller, const char *name);

/* The measured state, written in place. qd may be null (zero velocities). */
vfc_status vfc_set_state(vfc_controller *controller, const double *q, const double *qd, size_t n);
/* Only the joints, for frames from the caller's own kinematics (vfc_set_frame on "tip"). */
vfc_status vfc_set_joints(vfc_controller *controller, const double *q, const double *qd, size_t n);
/* pose: 16 doubles; jacobian: null, or len = 6 n doubles. */
vfc_status vfc_set_frame(vfc_controller *controller, const char *name, const double *pose,
                         const double *jacobian, size_t len);
vfc_status vfc_set_sensor(vfc_controller *controller, const char *name, const double *values, size_t len);

/* One cycle: dq (n doubles) receives the command; returns a VFC_CYCLE_* value,
 * or minus a vfc_status for a bad call. */
int32_t vfc_cycle(vfc_controller *controller, double *dq, size_t n);
size_t vfc_conflict_count(const vfc_controller *controller);
/* Fixture i relaxed (recovering) or in conflict (infeasible) in the last cycle
 * (null when out of range); valid until the next cycle. */
const char *vfc_conflict(const vfc_controller *controller, size_t i);
/* VFC_RECOVER (the default) or VFC_HOLD_STILL. */
vfc_status vfc_set_on_conflict(vfc_controller *controller, int32_t policy);
/* Every row of fixture name at priority level 1 (most important) to 255, or
 * back at the defaults with 0 (joint limits 1, constraints 2, objectives 3). */
vfc_status vfc_set_priority(vfc_controller *controller, const char *name, int32_t level);
/* The fixtures violated or relaxed since they were loaded: by name, source,
 * first and last cycle and depth. */
size_t vfc_violation_count(const vfc_controller *controller);
vfc_status vfc_violation(vfc_controller *controller, size_t i, vfc_violation_info *out);

/* A remote: runtime parameters and activation of one controller from another
 * thread (an operator console, a ROS parameter callback). Make it on the
 * controller's thread after loading; then use and free it on one other thread.
 * Changes reach the controller at the start of its next cycle. */
typedef struct VfcRemote vfc_remote;
vfc_status vfc_remote_new(vfc_controller *controller, vfc_remote **out);
void vfc_remote_free(vfc_remote *remote);
vfc_status vfc_remote_set_parameter(vfc_remote *remote, const char *name, const char *value);
/* on != 0 activates, 0 deactivates fixture `name`. */
vfc_status vfc_remote_activate(vfc_remote *remote, const char *name, int32_t on);

/* Heap allocations made by vfc on this thread so far. */
uint64_t vfc_allocations(void);

#ifdef __cplusplus
}
#endif

#endif /* VFC_H */
