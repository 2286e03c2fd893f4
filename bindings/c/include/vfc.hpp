// vfc for C++: a header-only wrapper of vfc.h. Move-only RAII handles; every
// failing call throws vfc::Error (the status and the library's message); the
// cycle returns its outcome instead, since an infeasible or refused cycle is
// not an error (dq is the hold-still command then). Arrays are std::span
// (C++20), so std::vector, std::array and Eigen's .data()/.size() all fit.
// Matrices are row-major: a pose is 16 doubles, a Jacobian 6 x n.
#ifndef VFC_HPP
#define VFC_HPP

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "vfc.h"

namespace vfc {

/// A failed call: its status and vfc's message.
class Error : public std::runtime_error {
  public:
    Error(vfc_status status, const std::string &message) : std::runtime_error(message), status_(status) {}
    vfc_status status() const noexcept { return status_; }

  private:
    vfc_status status_;
};

namespace detail {
inline void check(vfc_status s) {
    if (s != VFC_OK) throw Error(s, vfc_last_error());
}
inline const char *c_str(const std::string *s) { return s ? s->c_str() : nullptr; }
}  // namespace detail

/// The outcome of a cycle.
enum class Outcome : int32_t {
    Optimal = VFC_CYCLE_OPTIMAL,
    Infeasible = VFC_CYCLE_INFEASIBLE,
    Refused = VFC_CYCLE_REFUSED,
    Unsolved = VFC_CYCLE_UNSOLVED,
    Recovering = VFC_CYCLE_RECOVERING,
};

/// A fixture violated or relaxed, owned.
struct Violation {
    std::string name, source, unit;
    uint64_t first_cycle, last_cycle, cycles, relaxed_cycles;
    double worst_depth;
    bool soft;
    uint64_t overshoots; ///< cycles deeper than the step before allowed
};

/// A URDF chain with its kinematics.
class Robot {
  public:
    /// Reads the chain of the URDF at `path` (empty base/tip: the defaults).
    explicit Robot(const std::string &path, const std::string &base = "", const std::string &tip = "") {
        detail::check(vfc_robot_from_urdf(path.c_str(), base.empty() ? nullptr : base.c_str(),
                                          tip.empty() ? nullptr : tip.c_str(), &handle_));
    }
    /// The chain from this robot's base to `link`, as a robot of its own.
    Robot link(const std::string &link) const {
        vfc_robot *out = nullptr;
        detail::check(vfc_robot_link(handle_, link.c_str(), &out));
        return Robot(out);
    }
    Robot(Robot &&other) noexcept : handle_(std::exchange(other.handle_, nullptr)) {}
    Robot &operator=(Robot &&other) noexcept {
        std::swap(handle_, other.handle_);
        return *this;
    }
    Robot(const Robot &) = delete;
    Robot &operator=(const Robot &) = delete;
    ~Robot() { vfc_robot_free(handle_); }

    std::size_t dofs() const noexcept { return vfc_robot_dofs(handle_); }
    /// Position limits into `lower` and `upper` (n each), speed limits into
    /// `velocity` (n, or empty).
    void limits(std::span<double> lower, std::span<double> upper, std::span<double> velocity = {}) {
        if (lower.size() != upper.size() || (!velocity.empty() && velocity.size() != lower.size()))
            throw Error(VFC_SIZE, "the limit arrays differ in length");
        detail::check(vfc_robot_limits(handle_, lower.data(), upper.data(),
                                       velocity.empty() ? nullptr : velocity.data(), lower.size()));
    }
    /// The tip pose at q, row-major 4 x 4, into `pose` (16 doubles).
    void pose(std::span<const double> q, std::span<double, 16> pose) {
        detail::check(vfc_robot_pose(handle_, q.data(), q.size(), pose.data()));
    }
    /// The tip's 6 x n Jacobian at q, row-major, into `jacobian` (6 n doubles).
    void jacobian(std::span<const double> q, std::span<double> jacobian) {
        detail::check(vfc_robot_jacobian(handle_, q.data(), q.size(), jacobian.data(), jacobian.size()));
    }
    const vfc_robot *get() const noexcept { return handle_; }

  private:
    explicit Robot(vfc_robot *handle) noexcept : handle_(handle) {}
    vfc_robot *handle_ = nullptr;
};

/// A controller over a robot's joints (see vfc.h for the registry it holds).
class Controller {
  public:
    Controller(const Robot &robot, const std::vector<std::string> &frames = {},
               const std::vector<std::pair<std::string, std::string>> &sensors = {}) {
        std::vector<const char *> f, names, kinds;
        for (const auto &x : frames) f.push_back(x.c_str());
        for (const auto &[name, kind] : sensors) {
            names.push_back(name.c_str());
            kinds.push_back(kind.c_str());
        }
        detail::check(vfc_controller_new(robot.get(), f.data(), f.size(), names.data(), kinds.data(),
                                         names.size(), &handle_));
    }
    Controller(Controller &&other) noexcept : handle_(std::exchange(other.handle_, nullptr)) {}
    Controller &operator=(Controller &&other) noexcept {
        std::swap(handle_, other.handle_);
        return *this;
    }
    Controller(const Controller &) = delete;
    Controller &operator=(const Controller &) = delete;
    ~Controller() { vfc_controller_free(handle_); }

    /// Loads a .vf file; throws Error (status VFC_LOAD, the diagnostics as the
    /// message) and changes nothing if it has errors.
    void load_file(const std::string &path) { load(vfc_load_file(handle_, path.c_str())); }
    void load_str(const std::string &source, const std::string &path = "<string>") {
        load(vfc_load_str(handle_, source.c_str(), path.c_str()));
    }
    /// The last load's diagnostics.
    std::vector<vfc_diagnostic_info> diagnostics() const {
        std::vector<vfc_diagnostic_info> out(vfc_diagnostic_count(handle_));
        for (std::size_t i = 0; i < out.size(); i++) detail::check(vfc_diagnostic(handle_, i, &out[i]));
        return out;
    }
    void set_parameter(const std::string &name, const std::string &value) {
        detail::check(vfc_set_parameter(handle_, name.c_str(), value.c_str()));
    }
    void activate(const std::string &name) { detail::check(vfc_activate(handle_, name.c_str())); }
    void deactivate(const std::string &name) { detail::check(vfc_deactivate(handle_, name.c_str())); }

    /// Joint positions (and velocities, or none), and `tip` from the kinematics.
    void set_state(std::span<const double> q, std::span<const double> qd = {}) {
        if (!qd.empty() && qd.size() != q.size()) throw Error(VFC_SIZE, "q and qd differ in length");
        detail::check(vfc_set_state(handle_, q.data(), qd.empty() ? nullptr : qd.data(), q.size()));
    }
    /// Only the joints (frames from your own kinematics, set with set_frame).
    void set_joints(std::span<const double> q, std::span<const double> qd = {}) {
        if (!qd.empty() && qd.size() != q.size()) throw Error(VFC_SIZE, "q and qd differ in length");
        detail::check(vfc_set_joints(handle_, q.data(), qd.empty() ? nullptr : qd.data(), q.size()));
    }
    void set_frame(const char *name, std::span<const double, 16> pose, std::span<const double> jacobian = {}) {
        detail::check(vfc_set_frame(handle_, name, pose.data(), jacobian.empty() ? nullptr : jacobian.data(),
                                    jacobian.size()));
    }
    void set_sensor(const char *name, std::span<const double> values) {
        detail::check(vfc_set_sensor(handle_, name, values.data(), values.size()));
    }
    /// One cycle: `dq` receives the command (zero unless Optimal or
    /// Recovering). Throws only for a bad call (null handle, wrong size);
    /// allocates nothing.
    Outcome cycle(std::span<double> dq) {
        int32_t r = vfc_cycle(handle_, dq.data(), dq.size());
        if (r < 0) throw Error(static_cast<vfc_status>(-r), vfc_last_error());
        return static_cast<Outcome>(r);
    }
    /// The fixtures relaxed (Recovering) or in conflict (Infeasible) in the last cycle.
    std::vector<std::string> conflicts() const {
        std::vector<std::string> out;
        for (std::size_t i = 0; i < vfc_conflict_count(handle_); i++) out.emplace_back(vfc_conflict(handle_, i));
        return out;
    }
    /// Recover by the priority levels (true, the default) or hold still.
    void recover(bool on) { detail::check(vfc_set_on_conflict(handle_, on ? VFC_RECOVER : VFC_HOLD_STILL)); }
    /// Every row of `name` at `level` (1..255), or the defaults with 0.
    void set_priority(const std::string &name, int level) {
        detail::check(vfc_set_priority(handle_, name.c_str(), level));
    }
    /// The fixtures violated or relaxed since they were loaded.
    std::vector<Violation> violations() {
        std::vector<Violation> out;
        for (std::size_t i = 0; i < vfc_violation_count(handle_); i++) {
            vfc_violation_info v;
            detail::check(vfc_violation(handle_, i, &v));
            out.push_back({v.name, v.source, v.unit, v.first_cycle, v.last_cycle, v.cycles, v.relaxed_cycles,
                           v.worst_depth, v.soft, v.overshoots});
        }
        return out;
    }

    vfc_controller *get() noexcept { return handle_; }

  private:
    void load(vfc_status s) {
        if (s == VFC_LOAD) throw Error(s, vfc_diagnostics_text(handle_));
        detail::check(s);
    }
    vfc_controller *handle_ = nullptr;
};

/// Runtime parameters and activation of a controller from another thread:
/// make it on the controller's thread after loading, then move it to the other
/// thread; its changes reach the controller at the start of its next cycle.
class Remote {
  public:
    explicit Remote(Controller &controller) { detail::check(vfc_remote_new(controller.get(), &handle_)); }
    Remote(Remote &&other) noexcept : handle_(std::exchange(other.handle_, nullptr)) {}
    Remote &operator=(Remote &&other) noexcept {
        std::swap(handle_, other.handle_);
        return *this;
    }
    Remote(const Remote &) = delete;
    Remote &operator=(const Remote &) = delete;
    ~Remote() { vfc_remote_free(handle_); }

    void set_parameter(const std::string &name, const std::string &value) {
        detail::check(vfc_remote_set_parameter(handle_, name.c_str(), value.c_str()));
    }
    void activate(const std::string &name, bool on = true) {
        detail::check(vfc_remote_activate(handle_, name.c_str(), on ? 1 : 0));
    }

  private:
    vfc_remote *handle_ = nullptr;
};

}  // namespace vfc

#endif  // VFC_HPP
