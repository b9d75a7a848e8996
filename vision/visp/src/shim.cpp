// The C++ side of vigil-visp's cxx bridge: see include/shim.h.

#include "vigil-visp/include/shim.h"
#include "vigil-visp/src/ffi.rs.h"

#include <clocale>
#include <cstring>
#include <iostream>
#include <list>
#include <mutex>
#include <stdexcept>
#include <streambuf>
#include <string>
#include <vector>

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpConfig.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImagePoint.h>
#include <visp3/core/vpPoint.h>
#include <visp3/core/vpPoseVector.h>
#include <visp3/core/vpImage.h>
#include <visp3/detection/vpDetectorAprilTag.h>
#include <visp3/mbt/vpMbGenericTracker.h>
#include <visp3/mbt/vpMbtDistanceLine.h>
#include <visp3/visual_features/vpFeaturePoint.h>
#include <visp3/visp_modules.h>
#include <visp3/vs/vpServo.h>

namespace vigil_visp {
namespace {

// A stream buffer that swallows everything written to it.
class NullBuffer : public std::streambuf {
protected:
  int overflow(int c) override { return traits_type::not_eof(c); }
  std::streamsize xsputn(const char *, std::streamsize n) override { return n; }
};

// Puts the process's C locale back as it was when it goes out of scope: ViSP's XML parser
// (vpXmlParser, reading the tracker settings) sets LC_ALL to "C" for its number parsing and
// leaves it so, which turned a Python process's default text encoding into ASCII.
class KeptLocale {
public:
  KeptLocale() {
    const char *current = std::setlocale(LC_ALL, nullptr);
    saved_ = current != nullptr ? current : "";
  }
  ~KeptLocale() {
    if (!saved_.empty()) {
      std::setlocale(LC_ALL, saved_.c_str());
    }
  }
  KeptLocale(const KeptLocale &) = delete;
  KeptLocale &operator=(const KeptLocale &) = delete;

private:
  std::string saved_;
};

// Sends std::cout and std::cerr to a NullBuffer while at least one QuietStreams lives: ViSP
// prints progress to std::cout and, for failures it also reports by exception, messages to
// std::cerr. Calls on several threads share one redirection (counted under a mutex), so they
// do not serialise each other; the NullBuffer keeps no state, so concurrent writes are harmless.
class QuietStreams {
public:
  QuietStreams() {
    std::lock_guard<std::mutex> lock(shared().mutex);
    Shared &s = shared();
    if (s.depth++ == 0) {
      s.saved_out = std::cout.rdbuf(&s.sink);
      s.saved_err = std::cerr.rdbuf(&s.sink);
    }
  }
  ~QuietStreams() {
    std::lock_guard<std::mutex> lock(shared().mutex);
    Shared &s = shared();
    if (--s.depth == 0) {
      std::cout.rdbuf(s.saved_out);
      std::cerr.rdbuf(s.saved_err);
    }
  }
  QuietStreams(const QuietStreams &) = delete;
  QuietStreams &operator=(const QuietStreams &) = delete;

private:
  struct Shared {
    std::mutex mutex;
    NullBuffer sink;
    int depth = 0;
    std::streambuf *saved_out = nullptr;
    std::streambuf *saved_err = nullptr;
  };
  static Shared &shared() {
    static Shared s;
    return s;
  }
};

vpHomogeneousMatrix to_visp(const Matrix4 &m) {
  vpHomogeneousMatrix h;
  for (unsigned int r = 0; r < 4; ++r)
    for (unsigned int c = 0; c < 4; ++c)
      h[r][c] = m.m[4 * r + c];
  return h;
}

Matrix4 from_visp(const vpHomogeneousMatrix &h) {
  Matrix4 m;
  for (unsigned int r = 0; r < 4; ++r)
    for (unsigned int c = 0; c < 4; ++c)
      m.m[4 * r + c] = h[r][c];
  return m;
}

// Copies the caller's pixels (rows `stride` bytes apart) into a contiguous ViSP image.
void copy_into(const GrayImage &src, vpImage<unsigned char> &dst) {
  if (src.width == 0 || src.height == 0)
    throw std::invalid_argument("image is empty (" + std::to_string(src.width) + "x" +
                                std::to_string(src.height) + ")");
  if (src.stride < src.width ||
      src.pixels.size() < std::size_t(src.stride) * (src.height - 1) + src.width)
    throw std::invalid_argument("pixel buffer too small for the image size and stride");
  if (dst.getWidth() != src.width || dst.getHeight() != src.height)
    dst.resize(src.height, src.width);
  for (std::uint32_t r = 0; r < src.height; ++r)
    std::memcpy(dst[r], src.pixels.data() + std::size_t(r) * src.stride, src.width);
}

} // namespace

struct Tracker::State {
  explicit State(bool klt)
      : tracker(1, klt ? (vpMbGenericTracker::EDGE_TRACKER | vpMbGenericTracker::KLT_TRACKER)
                       : vpMbGenericTracker::EDGE_TRACKER) {
    tracker.setDisplayFeatures(false);
  }

  vpMbGenericTracker tracker;
  vpCameraParameters camera;
  vpImage<unsigned char> image;
  bool initialised = false;
};

Tracker::Tracker(bool klt) : state_(std::make_unique<State>(klt)) {}

Tracker::~Tracker() = default;

void Tracker::load_settings(rust::Str path) {
  QuietStreams quiet;
  KeptLocale locale;
  state_->tracker.loadConfigFile(std::string(path), false);
  state_->tracker.getCameraParameters(state_->camera);
}

void Tracker::load_model(rust::Str path) {
  QuietStreams quiet;
  KeptLocale locale;
  state_->tracker.loadModel(std::string(path), false);
}

Intrinsics Tracker::intrinsics() const {
  const vpCameraParameters &c = state_->camera;
  return Intrinsics{c.get_px(), c.get_py(), c.get_u0(), c.get_v0()};
}

Matrix4 Tracker::pose() const {
  vpHomogeneousMatrix c_m_o;
  state_->tracker.getPose(c_m_o);
  return from_visp(c_m_o);
}

void Tracker::init_from_pose(const GrayImage &image, const Matrix4 &c_m_o) {
  QuietStreams quiet;
  copy_into(image, state_->image);
  state_->initialised = false;
  state_->tracker.initFromPose(state_->image, to_visp(c_m_o));
  state_->initialised = true;
}

Matrix4 Tracker::init_from_points(const GrayImage &image, rust::Slice<const Correspondence> points) {
  QuietStreams quiet;
  copy_into(image, state_->image);
  std::vector<vpImagePoint> image_points;
  std::vector<vpPoint> object_points;
  for (const Correspondence &p : points) {
    image_points.emplace_back(p.v, p.u);
    object_points.emplace_back(p.x, p.y, p.z);
  }
  state_->initialised = false;
  state_->tracker.initFromPoints(state_->image, image_points, object_points);
  state_->initialised = true;
  return pose();
}

TrackOutcome Tracker::track(const GrayImage &image) {
  State &s = *state_;
  if (!s.initialised)
    throw std::logic_error("the tracker is not initialised (call an init method first)");
  if (image.width != s.image.getWidth() || image.height != s.image.getHeight())
    throw std::invalid_argument("image is " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                                " but the tracker was initialised on " + std::to_string(s.image.getWidth()) + "x" +
                                std::to_string(s.image.getHeight()));
  QuietStreams quiet;
  copy_into(image, s.image);
  TrackOutcome outcome;
  try {
    s.tracker.track(s.image);
  } catch (const vpException &e) {
    outcome.failure = rust::String(e.what());
  }
  vpHomogeneousMatrix c_m_o;
  s.tracker.getPose(c_m_o);
  outcome.c_m_o = from_visp(c_m_o);
  outcome.projection_error = s.tracker.computeCurrentProjectionError(s.image, c_m_o, s.camera);
  return outcome;
}

rust::Vec<ModelLine> Tracker::model_lines() const {
  // The edge tracker's lines at the finest scale: every 3-D line of the model and every side of
  // its polygonal faces, each once (ViSP merges the sides that faces share).
  std::list<vpMbtDistanceLine *> lines;
  state_->tracker.getLline(lines, 0);
  rust::Vec<ModelLine> out;
  for (const vpMbtDistanceLine *line : lines) {
    if (line == nullptr || line->p1 == nullptr || line->p2 == nullptr)
      continue;
    ModelLine m;
    m.a = {line->p1->get_oX(), line->p1->get_oY(), line->p1->get_oZ()};
    m.b = {line->p2->get_oX(), line->p2->get_oY(), line->p2->get_oZ()};
    out.push_back(m);
  }
  return out;
}

bool klt_available() {
#if defined(VISP_HAVE_MODULE_KLT) && defined(VISP_HAVE_OPENCV)
  return true;
#else
  return false;
#endif
}

std::unique_ptr<Tracker> new_tracker(bool klt) {
  if (klt && !klt_available())
    throw std::invalid_argument("this ViSP build has no KLT tracker (needs VISP_HAVE_MODULE_KLT and OpenCV)");
  return std::make_unique<Tracker>(klt);
}

Matrix4 matrix_from_pose_vector(const std::array<double, 6> &pose) {
  vpPoseVector p(pose[0], pose[1], pose[2], pose[3], pose[4], pose[5]);
  return from_visp(vpHomogeneousMatrix(p));
}

rust::Vec<TagCorners> detect_apriltags(const GrayImage &image, std::uint32_t family, float decimate) {
  if (family > vpDetectorAprilTag::TAG_STANDARD52h13)
    throw std::invalid_argument("unknown vpDetectorAprilTag family " + std::to_string(family));
  QuietStreams quiet;
  vpImage<unsigned char> I;
  copy_into(image, I);
  vpDetectorAprilTag detector(static_cast<vpDetectorAprilTag::vpAprilTagFamily>(family));
  detector.setAprilTagQuadDecimate(decimate);
  detector.setAprilTagNbThreads(1);
  detector.detect(I);
  const std::vector<std::vector<vpImagePoint>> corners = detector.getTagsCorners();
  const std::vector<int> ids = detector.getTagsId();
  rust::Vec<TagCorners> tags;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    TagCorners tag;
    tag.id = ids[k];
    for (std::size_t c = 0; c < 4; ++c) {
      tag.corners[2 * c] = corners[k][c].get_u();
      tag.corners[2 * c + 1] = corners[k][c].get_v();
    }
    tags.push_back(tag);
  }
  return tags;
}

ServoOutput servo_control_law(rust::Slice<const PointFeature> current, rust::Slice<const PointFeature> desired,
                              std::uint32_t interaction, double gain) {
  if (current.size() != desired.size() || current.empty())
    throw std::invalid_argument("need as many current as desired points, at least one (got " +
                                std::to_string(current.size()) + " and " + std::to_string(desired.size()) + ")");
  if (interaction > vpServo::MEAN)
    throw std::invalid_argument("unknown vpServo interaction matrix type " + std::to_string(interaction));
  QuietStreams quiet;
  std::vector<vpFeaturePoint> s(current.size()), s_star(desired.size());
  vpServo task;
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(static_cast<vpServo::vpServoIteractionMatrixType>(interaction),
                                vpServo::PSEUDO_INVERSE);
  task.setLambda(gain);
  for (std::size_t k = 0; k < s.size(); ++k) {
    s[k].buildFrom(current[k].x, current[k].y, current[k].z);
    s_star[k].buildFrom(desired[k].x, desired[k].y, desired[k].z);
    task.addFeature(s[k], s_star[k]);
  }
  const vpColVector v = task.computeControlLaw();
  const vpColVector e = task.getError();
  const vpMatrix L = task.getInteractionMatrix();
  ServoOutput out;
  for (unsigned int k = 0; k < 6; ++k)
    out.velocity[k] = v[k];
  for (unsigned int k = 0; k < e.getRows(); ++k)
    out.error.push_back(e[k]);
  for (unsigned int r = 0; r < L.getRows(); ++r)
    for (unsigned int c = 0; c < L.getCols(); ++c)
      out.interaction.push_back(L[r][c]);
  return out;
}

// One vpServo step with every option. With `continuity`, the task first sees `initial` at t = 0
// (computeControlLaw(0) stores J1+ e(0)), then `current` at t: the continuity term of
// computeControlLaw(t).
ServoOutput servo_step(rust::Slice<const PointFeature> initial, rust::Slice<const PointFeature> current,
                       rust::Slice<const PointFeature> desired, const ServoOptions &options) {
  if (current.size() != desired.size() || current.empty())
    throw std::invalid_argument("need as many current as desired points, at least one (got " +
                                std::to_string(current.size()) + " and " + std::to_string(desired.size()) + ")");
  if (options.continuity && initial.size() != current.size())
    throw std::invalid_argument("need as many initial as current points (got " + std::to_string(initial.size()) +
                                " and " + std::to_string(current.size()) + ")");
  if (options.interaction > vpServo::MEAN)
    throw std::invalid_argument("unknown vpServo interaction matrix type " + std::to_string(options.interaction));
  if (options.inversion > 1)
    throw std::invalid_argument("unknown vpServo inversion type " + std::to_string(options.inversion));
  QuietStreams quiet;
  std::vector<vpFeaturePoint> s(current.size()), s_star(desired.size());
  vpServo task;
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(static_cast<vpServo::vpServoIteractionMatrixType>(options.interaction),
                                options.inversion == 0 ? vpServo::PSEUDO_INVERSE : vpServo::TRANSPOSE);
  if (options.adaptive)
    task.setLambda(options.gain_at_zero, options.gain_at_infinity, options.slope_at_zero);
  else
    task.setLambda(options.gain);
  task.setMu(options.mu);
  for (std::size_t k = 0; k < s.size(); ++k) {
    const PointFeature &first = options.continuity ? initial[k] : current[k];
    s[k].buildFrom(first.x, first.y, first.z);
    s_star[k].buildFrom(desired[k].x, desired[k].y, desired[k].z);
    task.addFeature(s[k], s_star[k]);
  }
  vpColVector v;
  if (options.continuity) {
    task.computeControlLaw(0.0);
    for (std::size_t k = 0; k < s.size(); ++k)
      s[k].buildFrom(current[k].x, current[k].y, current[k].z);
    v = task.computeControlLaw(options.t);
  } else {
    v = task.computeControlLaw();
  }
  const vpColVector e = task.getError();
  const vpMatrix L = task.getInteractionMatrix();
  ServoOutput out;
  for (unsigned int k = 0; k < 6; ++k)
    out.velocity[k] = v[k];
  for (unsigned int k = 0; k < e.getRows(); ++k)
    out.error.push_back(e[k]);
  for (unsigned int r = 0; r < L.getRows(); ++r)
    for (unsigned int c = 0; c < L.getCols(); ++c)
      out.interaction.push_back(L[r][c]);
  return out;
}

} // namespace vigil_visp
