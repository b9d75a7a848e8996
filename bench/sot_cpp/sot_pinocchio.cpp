// The benchmark's four-level stack of tasks on hrp2c written in C++ with Pinocchio's C++ API and
// Eigen: the baseline vigil's step is measured against (bench/sot_vs_pinocchio.py drives it).
//
// Stack (as bench/sot_vs_pinocchio.py and vigil's `SotBenchmark`):
//   1. `left_foot`, `right_foot` 6-D poses + 3-D CoM (15 rows), rate 10 /s, damping 1e-3;
//   2. 5 image points seen by the head camera (10 rows: point interaction matrices times the
//      camera's optical-frame Jacobian), 5 /s, 1e-2;
//   3. joint limits as one-sided velocity bounds −λ(q − lo') ≤ q̇ ≤ λ(hi' − q), lo' and hi'
//      min(0.05, range/2) inside the range, 10 /s, 1e-2: a step solves the stack with no limit
//      row active, then again with the rows whose bound q̇ violates, until none is added;
//   4. the `home` posture (30 rows), 1 /s, 1e-2.
// Eq. (7): for each level, J~ = J P, q̇ += J~ᵀ(J~J~ᵀ + k²I)⁻¹(−λe − J q̇) with the damped inverse
// taken on the rank-truncated J~ (singular values, or QR pivots, below 1e-6 of the largest count
// as zero), P -= (orthonormal basis of J~'s rows)(…)ᵀ; the last level by one Cholesky of the
// damped Gram matrix. Two decompositions of J~ for the non-last levels (`--solver`):
//   qr  (default): Eigen::ColPivHouseholderQR of J~ᵀ = Q R Πᵀ; rank r from R's pivots; the basis
//        is Q's first r columns and the damped step Q_r (R_r R_rᵀ + k²I)⁻¹ R_r Πᵀ ρ (Eigen::LLT
//        of an r×r matrix);
//   svd: Eigen::JacobiSVD of J~ (thin U, V), the step V_r diag(σ/(σ²+k²)) U_rᵀ ρ and P -= V_r V_rᵀ.
// The last level (posture: unit rows) uses J~J~ᵀ = P[s, s] and J~ᵀ = P[:, s] (P is a symmetric
// projector) and Eigen::LLT, and its step is multiplied by P once more (eq. 7's P_{i-1} J~ᵀ; the
// steps of the other levels lie in the span of J~'s rows already); joint-limit rows are also
// read off P. All work buffers are
// allocated once; a step is forward kinematics + every task error and Jacobian + the solve.
//
// Usage: sot_pinocchio PROBLEM [--solver qr|svd], then commands on standard input, one a line:
//   solve    → "qdot" + nv numbers (q̇ in MuJoCo's velocity layout: free-joint linear velocity in
//              the world frame, angular in the base frame)
//   errors   → one line "error L" + the level's stacked error after a step, L = 0…3 (limits:
//              one entry per joint, 0 where no bound is active)
//   time N   → "seconds" + the mean time of one step over N steps, looped in C++
//   time-tasks N → the same for the kinematics and task rows alone (no solve)
//   quit
// PROBLEM is the text file bench/sot_vs_pinocchio.py writes (`mjcf`, `q`, `home`, `foot`, `com`,
// `camera`, `point`, `inertia`, `range` lines; see `read_problem`).

#include <algorithm>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/parsers/mjcf.hpp>
#include <pinocchio/spatial.hpp>

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <Eigen/SVD>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using pinocchio::SE3;

constexpr double kRankTolerance = 1e-6;
constexpr double kMargin = 0.05;
// A velocity this close to its bound (rad/s) is on it.
constexpr double kBoundTolerance = 1e-9;
constexpr double kRates[4] = {10.0, 5.0, 10.0, 1.0};
constexpr double kDampings[4] = {1e-3, 1e-2, 1e-2, 1e-2};

[[noreturn]] void fail(const std::string& what) { throw std::runtime_error(what); }

/// MuJoCo's unit quaternion (w, x, y, z) as a rotation matrix.
Eigen::Matrix3d rotation(double w, double x, double y, double z) {
  return Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
}

/// Mass properties of one MuJoCo body in its body frame: mass, centre `ipos`, principal axes
/// `iquat` (w, x, y, z) and principal moments `diag` (MuJoCo's compiled values).
struct BodyInertia {
  double mass;
  Eigen::Vector3d ipos;
  Eigen::Vector4d iquat;
  Eigen::Vector3d diag;
};

/// Everything the benchmark stack needs that is not in the MJCF.
struct Problem {
  std::string mjcf;
  VectorXd q, home;  // MuJoCo qpos layout (free-joint quaternion w, x, y, z)
  std::vector<std::pair<std::string, Eigen::Matrix<double, 7, 1>>> feet;  // site, x y z w x y z
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  std::string camera_body;
  Eigen::Matrix<double, 7, 1> camera;  // camera pose in its body: x y z w x y z (MuJoCo camera)
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> desired;
  std::map<std::string, BodyInertia> inertias;
  std::map<std::string, std::pair<double, double>> ranges;
};

std::vector<double> numbers(std::istringstream& in, const std::string& file, int line,
                            const std::string& key, size_t expected) {
  std::vector<double> out;
  double v;
  while (in >> v) out.push_back(v);
  if (!in.eof()) fail(file + ":" + std::to_string(line) + ": `" + key + "`: not a number");
  if (expected != 0 && out.size() != expected)
    fail(file + ":" + std::to_string(line) + ": `" + key + "`: expected " +
         std::to_string(expected) + " numbers, got " + std::to_string(out.size()));
  return out;
}

/// Reads the problem file: one item a line, `key [name] numbers…`.
///   mjcf PATH | q v… | home v… | com x y z | foot SITE x y z w x y z
///   camera BODY x y z w x y z | point X Y Z u v | inertia BODY mass x y z w x y z d1 d2 d3
///   (one `inertia` line per body, jointed or welded)
///   range JOINT lo hi
Problem read_problem(const std::string& file) {
  std::ifstream stream(file);
  if (!stream) fail(file + ": cannot open the problem file");
  Problem p;
  std::string text;
  int line = 0;
  while (std::getline(stream, text)) {
    ++line;
    std::istringstream in(text);
    std::string key, name;
    if (!(in >> key) || key[0] == '#') continue;
    auto vec = [&](size_t n) { return numbers(in, file, line, key, n); };
    auto named = [&] {
      if (!(in >> name)) fail(file + ":" + std::to_string(line) + ": `" + key + "`: no name");
    };
    if (key == "mjcf") {
      if (!(in >> p.mjcf)) fail(file + ":" + std::to_string(line) + ": `mjcf`: no path");
    } else if (key == "q" || key == "home") {
      auto v = vec(0);
      (key == "q" ? p.q : p.home) = Eigen::Map<VectorXd>(v.data(), Index(v.size()));
    } else if (key == "com") {
      auto v = vec(3);
      p.com << v[0], v[1], v[2];
    } else if (key == "foot") {
      named();
      auto v = vec(7);
      p.feet.emplace_back(name, Eigen::Map<Eigen::Matrix<double, 7, 1>>(v.data()));
    } else if (key == "camera") {
      named();
      auto v = vec(7);
      p.camera_body = name;
      p.camera = Eigen::Map<Eigen::Matrix<double, 7, 1>>(v.data());
    } else if (key == "point") {
      auto v = vec(5);
      p.points.emplace_back(v[0], v[1], v[2]);
      p.desired.emplace_back(v[3], v[4]);
    } else if (key == "inertia") {
      named();
      auto v = vec(11);
      p.inertias[name] = {v[0], Eigen::Vector3d(v[1], v[2], v[3]),
                          Eigen::Vector4d(v[4], v[5], v[6], v[7]),
                          Eigen::Vector3d(v[8], v[9], v[10])};
    } else if (key == "range") {
      named();
      auto v = vec(2);
      p.ranges[name] = {v[0], v[1]};
    } else {
      fail(file + ":" + std::to_string(line) + ": unknown key `" + key + "`");
    }
  }
  if (p.mjcf.empty()) fail(file + ": no `mjcf` line");
  if (p.q.size() == 0 || p.home.size() != p.q.size())
    fail(file + ": `q` and `home` must both be given, with the same length");
  if (p.feet.size() != 2) fail(file + ": expected 2 `foot` lines, got " + std::to_string(p.feet.size()));
  if (p.camera_body.empty()) fail(file + ": no `camera` line");
  if (p.points.size() != 5) fail(file + ": expected 5 `point` lines, got " + std::to_string(p.points.size()));
  return p;
}

/// MuJoCo qpos → Pinocchio q (free-joint quaternion reordered to x, y, z, w).
VectorXd to_pinocchio(const VectorXd& q) {
  VectorXd out = q;
  out.segment<4>(3) << q[4], q[5], q[6], q[3];
  return out;
}

/// One row per joint (limits, posture): Pinocchio's q and v indices and MuJoCo's range.
struct JointRow {
  Index iq, iv;
  double lo, hi;
};

/// Rank-truncated damped step and projector update of one non-last level (see the header).
class LevelSolver {
 public:
  LevelSolver(Index n, bool use_svd) : n_(n), use_svd_(use_svd), ws_(n) {}

  /// q̇ += step of the level with projected Jacobian `jt` (m×n, rows of J P) and residual `rho`;
  /// P -= basis basisᵀ.
  void apply(const MatrixXd& jt, const VectorXd& rho, double damping, VectorXd& qdot,
             MatrixXd& projector) {
    const Index m = jt.rows();
    if (use_svd_) {
      if (svd_.rows() != m) svd_ = Eigen::JacobiSVD<MatrixXd>(m, n_, Eigen::ComputeThinU | Eigen::ComputeThinV);
      svd_.compute(jt, Eigen::ComputeThinU | Eigen::ComputeThinV);
      const auto& s = svd_.singularValues();
      Index r = 0;
      while (r < s.size() && s[r] > kRankTolerance * s[0]) ++r;
      coef_.resize(r);
      coef_.noalias() = svd_.matrixU().leftCols(r).transpose() * rho;
      coef_.array() *= s.head(r).array() / (s.head(r).array().square() + damping * damping);
      qdot.noalias() += svd_.matrixV().leftCols(r) * coef_;
      projector.noalias() -= svd_.matrixV().leftCols(r) * svd_.matrixV().leftCols(r).transpose();
      return;
    }
    jtt_ = jt.transpose();
    if (qr_.rows() != n_ || qr_.cols() != m) {
      qr_ = Eigen::ColPivHouseholderQR<MatrixXd>(n_, m);
      qr_.setThreshold(kRankTolerance);
    }
    qr_.compute(jtt_);
    const Index r = qr_.rank();
    // J~ᵀ Π = Q R, truncated to J~ᵀ ≈ Q_r S Πᵀ with S the first r rows of R; since Q_rᵀQ_r = I
    // and Π is orthogonal, J~ᵀ(J~J~ᵀ + k²I)⁻¹ρ = Q_r (S Sᵀ + k²I)⁻¹ S Πᵀρ.
    rho_p_.noalias() = qr_.colsPermutation().transpose() * rho;
    s_ = qr_.matrixR().topRows(r).template triangularView<Eigen::Upper>();
    gram_.resize(r, r);
    gram_.noalias() = s_ * s_.transpose();
    gram_.diagonal().array() += damping * damping;
    llt_.compute(gram_);
    coef_.noalias() = s_ * rho_p_;
    llt_.solveInPlace(coef_);
    basis_.setIdentity(n_, r);
    ws_.resize(r);
    qr_.householderQ().applyThisOnTheLeft(basis_, ws_);
    qdot.noalias() += basis_ * coef_;
    projector.noalias() -= basis_ * basis_.transpose();
  }

 private:
  Index n_;
  bool use_svd_;
  Eigen::JacobiSVD<MatrixXd> svd_;
  Eigen::ColPivHouseholderQR<MatrixXd> qr_;
  Eigen::LLT<MatrixXd> llt_;
  MatrixXd jtt_, s_, gram_, basis_;
  VectorXd rho_p_, coef_;
  Eigen::RowVectorXd ws_;
};

class Stack {
 public:
  Stack(const Problem& p, bool use_svd) : problem_(p) {
    pinocchio::mjcf::buildModel(p.mjcf, model_);
    // MuJoCo's compiled inertias (Pinocchio's parser does not derive them from the geoms),
    // each body's in the frame of the joint that moves it: a body welded to its parent (a sole
    // plate under its ankle) adds to its parent's joint.
    std::vector<int> assigned(size_t(model_.njoints), 0);
    for (pinocchio::JointIndex j = 1; j < pinocchio::JointIndex(model_.njoints); ++j)
      model_.inertias[j] = pinocchio::Inertia::Zero();
    for (const auto& f : model_.frames) {
      if (f.type != pinocchio::BODY || !p.inertias.count(f.name)) continue;
      const BodyInertia& b = p.inertias.at(f.name);
      const Eigen::Matrix3d r =
          f.placement.rotation() * rotation(b.iquat[0], b.iquat[1], b.iquat[2], b.iquat[3]);
      model_.inertias[f.parentJoint] += pinocchio::Inertia(
          b.mass, f.placement.act(b.ipos), r * b.diag.asDiagonal() * r.transpose());
      ++assigned[f.parentJoint];
    }
    for (pinocchio::JointIndex j = 1; j < pinocchio::JointIndex(model_.njoints); ++j)
      if (assigned[j] < 1)
        fail("joint `" + model_.names[j] + "`: no `inertia` line for its bodies");
    // The head camera's OpenCV/ViSP optical frame (MuJoCo cameras look along −z, y up).
    if (!model_.existBodyName(p.camera_body)) fail("camera body `" + p.camera_body + "` not in the model");
    const auto& head = model_.frames[model_.getBodyId(p.camera_body)];
    const Eigen::Vector3d flip(1.0, -1.0, -1.0);
    const SE3 body_camera(
        rotation(p.camera[3], p.camera[4], p.camera[5], p.camera[6]) * flip.asDiagonal(),
        p.camera.head<3>());
    camera_ = model_.addFrame(pinocchio::Frame("head_camera_optical", head.parentJoint,
                                               head.placement * body_camera, pinocchio::OP_FRAME));
    for (const auto& [site, pose] : p.feet) {
      if (!model_.existFrame(site)) fail("foot frame `" + site + "` not in the model");
      feet_.push_back(model_.getFrameId(site));
      targets_.emplace_back(rotation(pose[3], pose[4], pose[5], pose[6]), pose.head<3>());
    }
    for (pinocchio::JointIndex j = 2; j < pinocchio::JointIndex(model_.njoints); ++j) {
      const auto& name = model_.names[j];
      if (!p.ranges.count(name)) fail("no `range` line for joint `" + name + "`");
      const auto& jm = model_.joints[j];
      joints_.push_back({jm.idx_q(), jm.idx_v(), p.ranges.at(name).first, p.ranges.at(name).second});
    }
    if (model_.nq != p.q.size())
      fail("`q` has " + std::to_string(p.q.size()) + " entries, the model nq = " + std::to_string(model_.nq));
    data_ = pinocchio::Data(model_);
    q_ = to_pinocchio(p.q);
    home_ = to_pinocchio(p.home);

    const Index n = model_.nv, k = Index(joints_.size());
    j_top_ = MatrixXd::Zero(15, n);
    e_top_.resize(15);
    j_cam_ = MatrixXd::Zero(6, n);
    interaction_.resize(10, 6);
    j_gaze_.resize(10, n);
    e_gaze_.resize(10);
    e_limits_.resize(k);
    e_posture_.resize(k);
    limit_rows_.reserve(size_t(k));
    jt_.resize(15, n);
    rho_.resize(15);
    projector_.resize(n, n);
    qdot_.resize(n);
    last_gram_.resize(k, k);
    last_rho_.resize(k);
    last_step_.resize(n);
    last_llt_ = Eigen::LLT<MatrixXd>(k);
    levels_.reserve(3);
    for (int i = 0; i < 3; ++i) levels_.emplace_back(n, use_svd);
  }

  /// Forward kinematics and every task's error and Jacobian at the problem's configuration.
  void tasks() {
    const VectorXd& q = q_;
    pinocchio::forwardKinematics(model_, data_, q);
    pinocchio::jacobianCenterOfMass(model_, data_, false);  // also data.J and data.com[0]
    pinocchio::updateFramePlacements(model_, data_);
    for (size_t f = 0; f < 2; ++f) {
      const SE3& pose = data_.oMf[feet_[f]];
      e_top_.segment<3>(6 * Index(f)) = pose.translation() - targets_[f].translation();
      e_top_.segment<3>(6 * Index(f) + 3) =
          pinocchio::log3(pose.rotation() * targets_[f].rotation().transpose());
      pinocchio::getFrameJacobian(model_, data_, feet_[f], pinocchio::LOCAL_WORLD_ALIGNED,
                                  j_top_.middleRows<6>(6 * Index(f)));
    }
    e_top_.tail<3>() = data_.com[0] - problem_.com;
    j_top_.bottomRows<3>() = data_.Jcom;

    pinocchio::getFrameJacobian(model_, data_, camera_, pinocchio::LOCAL, j_cam_);
    const SE3& cam = data_.oMf[camera_];
    for (Index i = 0; i < 5; ++i) {
      const Eigen::Vector3d c = cam.actInv(problem_.points[size_t(i)]);
      const double x = c[0] / c[2], y = c[1] / c[2], iz = 1.0 / c[2];
      e_gaze_[2 * i] = x - problem_.desired[size_t(i)][0];
      e_gaze_[2 * i + 1] = y - problem_.desired[size_t(i)][1];
      interaction_.row(2 * i) << -iz, 0.0, x * iz, x * y, -(1.0 + x * x), y;
      interaction_.row(2 * i + 1) << 0.0, -iz, y * iz, 1.0 + y * y, -x * y, -x;
    }
    j_gaze_.noalias() = interaction_ * j_cam_;

    limit_rows_.clear();
    for (size_t r = 0; r < joints_.size(); ++r) {
      const JointRow& j = joints_[r];
      e_limits_[Index(r)] = 0.0;
      e_posture_[Index(r)] = q[j.iq] - home_[j.iq];
    }
  }

  /// One control step at the problem's configuration: tasks, then eq. (7) with the joint-limit
  /// bounds' active set. q̇ in Pinocchio's layout.
  void step() {
    tasks();
    for (;;) {
      pass();
      bool added = false;
      for (size_t r = 0; r < joints_.size(); ++r) {
        const JointRow& j = joints_[r];
        if (std::find(limit_rows_.begin(), limit_rows_.end(), r) != limit_rows_.end()) continue;
        const double m = std::min(kMargin, 0.5 * (j.hi - j.lo)), v = q_[j.iq], w = qdot_[j.iv];
        if (w < -kRates[2] * (v - (j.lo + m)) - kBoundTolerance) {
          e_limits_[Index(r)] = v - (j.lo + m);
        } else if (w > kRates[2] * ((j.hi - m) - v) + kBoundTolerance) {
          e_limits_[Index(r)] = v - (j.hi - m);
        } else {
          continue;
        }
        limit_rows_.push_back(r);
        added = true;
      }
      if (!added) return;
      std::sort(limit_rows_.begin(), limit_rows_.end());
    }
  }

  /// One pass of eq. (7) with the limit rows active now.
  void pass() {
    const Index n = model_.nv;
    qdot_.setZero();
    projector_.setIdentity();
    // Dense levels: feet + CoM, gaze.
    const MatrixXd* jac[2] = {&j_top_, &j_gaze_};
    const VectorXd* err[2] = {&e_top_, &e_gaze_};
    for (int l = 0; l < 2; ++l) {
      const Index m = jac[l]->rows();
      jt_.resize(m, n);
      rho_.resize(m);
      rho_.noalias() = -kRates[l] * *err[l];
      rho_.noalias() -= *jac[l] * qdot_;
      jt_.noalias() = *jac[l] * projector_;
      levels_[size_t(l)].apply(jt_, rho_, kDampings[l], qdot_, projector_);
    }
    // Joint limits: unit rows, so J~ = rows of P.
    if (!limit_rows_.empty()) {
      const Index m = Index(limit_rows_.size());
      jt_.resize(m, n);
      rho_.resize(m);
      for (Index a = 0; a < m; ++a) {
        const JointRow& j = joints_[limit_rows_[size_t(a)]];
        jt_.row(a) = projector_.row(j.iv);
        rho_[a] = -kRates[2] * e_limits_[Index(limit_rows_[size_t(a)])] - qdot_[j.iv];
      }
      levels_[2].apply(jt_, rho_, kDampings[2], qdot_, projector_);
    }
    // Posture, the last level: J~J~ᵀ + k²I = P[s, s] + k²I, step P[:, s] y.
    const Index k = Index(joints_.size());
    for (Index a = 0; a < k; ++a) {
      const Index va = joints_[size_t(a)].iv;
      last_rho_[a] = -kRates[3] * e_posture_[a] - qdot_[va];
      for (Index b = 0; b < k; ++b) last_gram_(a, b) = projector_(va, joints_[size_t(b)].iv);
      last_gram_(a, a) += kDampings[3] * kDampings[3];
    }
    last_llt_.compute(last_gram_);
    last_llt_.solveInPlace(last_rho_);
    last_step_.setZero();
    for (Index a = 0; a < k; ++a) last_step_ += last_rho_[a] * projector_.col(joints_[size_t(a)].iv);
    // Projected once more (eq. 7's P_{i-1} J~ᵀ): y's components along directions the higher
    // levels fixed are ≈ ρ/k², and P's rounding would otherwise carry them into q̇.
    qdot_.noalias() += projector_ * last_step_;
  }

  /// q̇ of the last step in MuJoCo's layout (free-joint linear velocity in the world frame).
  VectorXd qdot_mujoco() const {
    VectorXd out = qdot_;
    const Eigen::Quaterniond base(q_[6], q_[3], q_[4], q_[5]);
    out.head<3>() = base.normalized().toRotationMatrix() * qdot_.head<3>();
    return out;
  }

  std::vector<const VectorXd*> errors() const { return {&e_top_, &e_gaze_, &e_limits_, &e_posture_}; }

 private:
  const Problem& problem_;
  pinocchio::Model model_;
  pinocchio::Data data_;
  pinocchio::FrameIndex camera_;
  std::vector<pinocchio::FrameIndex> feet_;
  std::vector<SE3> targets_;
  std::vector<JointRow> joints_;
  VectorXd q_, home_;
  MatrixXd j_top_, j_cam_, interaction_, j_gaze_, jt_, projector_, last_gram_;
  VectorXd e_top_, e_gaze_, e_limits_, e_posture_, rho_, qdot_, last_rho_, last_step_;
  std::vector<size_t> limit_rows_;
  std::vector<LevelSolver> levels_;
  Eigen::LLT<MatrixXd> last_llt_;
};

void print(const char* label, const VectorXd& v) {
  std::printf("%s", label);
  for (Index i = 0; i < v.size(); ++i) std::printf(" %.17g", v[i]);
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  try {
    std::string file, solver = "qr";
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--solver" && i + 1 < argc) solver = argv[++i];
      else if (file.empty() && a[0] != '-') file = a;
      else fail("usage: sot_pinocchio PROBLEM [--solver qr|svd]");
    }
    if (file.empty()) fail("usage: sot_pinocchio PROBLEM [--solver qr|svd]");
    if (solver != "qr" && solver != "svd") fail("--solver: expected qr or svd, got `" + solver + "`");
    const Problem problem = read_problem(file);
    Stack stack(problem, solver == "svd");
    std::string line;
    while (std::getline(std::cin, line)) {
      std::istringstream in(line);
      std::string cmd;
      in >> cmd;
      if (cmd == "solve") {
        stack.step();
        print("qdot", stack.qdot_mujoco());
      } else if (cmd == "errors") {
        stack.step();
        auto errors = stack.errors();
        for (size_t l = 0; l < errors.size(); ++l) print(("error " + std::to_string(l)).c_str(), *errors[l]);
      } else if (cmd == "time" || cmd == "time-tasks") {
        long n = 0;
        if (!(in >> n) || n <= 0) fail(cmd + ": expected a positive step count, got `" + line + "`");
        const bool tasks_only = cmd == "time-tasks";
        stack.step();
        const auto start = std::chrono::steady_clock::now();
        for (long i = 0; i < n; ++i) tasks_only ? stack.tasks() : stack.step();
        const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
        std::printf("seconds %.9g\n", took.count() / double(n));
      } else if (cmd == "quit") {
        break;
      } else if (!cmd.empty()) {
        fail("unknown command `" + cmd + "` (solve, errors, time N, quit)");
      }
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sot_pinocchio: %s\n", e.what());
    return 1;
  }
  return 0;
}
