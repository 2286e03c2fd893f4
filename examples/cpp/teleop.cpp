// The teleoperation example (examples/teleop_plane) as a C++ control loop on
// vfc's C API: the goal moves through the scenario's waypoints in 6 s, the
// robot integrates dq within its joint limits at 500 Hz, as `vfc run` does,
// so the two give the same joint trajectory (a test compares them to 1e-12).
// Prints the joint positions every 500 cycles and at the end.
//
//   teleop [REPOSITORY]   (default: the current folder)
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include <vfc.hpp>

int main(int argc, char **argv) {
    const std::string root = argc > 1 ? argv[1] : ".";
    try {
        vfc::Robot robot(root + "/fixtures/robots/lbr7.urdf");
        vfc::Controller ctl(robot, {"goal"});
        ctl.load_file(root + "/examples/teleop_plane/teleop.vf");

        constexpr std::size_t n = 7;
        constexpr double rate = 500, dt = 1 / rate, duration = 6;
        constexpr int cycles = 4000;
        const double deg = 3.14159265358979323846 / 180;
        std::array<double, n> q{0, 40 * deg, 0, -80 * deg, 0, 60 * deg, 0}, qd{}, dq{}, lower{}, upper{};
        robot.limits(lower, upper);
        const std::array<std::array<double, 3>, 4> points{{
            {0.60, 0, 0.22}, {0.60, 0.15, 0.02}, {0.45, 0.15, 0.02}, {0.45, -0.10, 0.25}}};
        std::array<double, 16> goal{};
        robot.pose(q, goal);  // the goal keeps the tool's start orientation

        for (int k = 0; k < cycles; k++) {
            const double t = k * dt;
            const double s = std::min(t / duration, 1.0) * (points.size() - 1);
            const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(s), points.size() - 2);
            for (int a = 0; a < 3; a++) {
                const double p = t >= duration ? points.back()[a]
                                               : points[i][a] + (points[i + 1][a] - points[i][a]) * (s - i);
                goal[4 * a + 3] = p;
            }
            if (k % 500 == 0 || k == cycles - 1) {
                std::printf("%d", k);
                for (double v : q) std::printf(" %.17g", v);
                std::printf("\n");
            }
            ctl.set_frame("goal", goal);
            ctl.set_state(q, qd);
            // Optimal, or the recovery step of fixtures in conflict: both are commands.
            const vfc::Outcome outcome = ctl.cycle(dq);
            if (outcome == vfc::Outcome::Optimal || outcome == vfc::Outcome::Recovering) {
                for (std::size_t j = 0; j < n; j++) {
                    const double next = std::clamp(q[j] + dq[j], lower[j], upper[j]);
                    qd[j] = (next - q[j]) / dt;
                    q[j] = next;
                }
            } else {
                qd.fill(0);
            }
        }
    } catch (const vfc::Error &e) {
        std::fprintf(stderr, "vfc error %d: %s\n", static_cast<int>(e.status()), e.what());
        return 1;
    }
    return 0;
}
