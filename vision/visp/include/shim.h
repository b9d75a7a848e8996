// The C++ side of vigil-visp's cxx bridge (see src/ffi.rs for the Rust side).
//
// Every entry point converts between plain data (row-major 4x4 arrays, pixel buffers, small
// structs) and ViSP's types, silences ViSP's std::cout and std::cerr chatter while it runs, and
// lets C++ exceptions travel to Rust as cxx errors (std::exception::what() is the message).
// No ViSP header is included here, so that ViSP is compiled in one translation unit only
// (src/shim.cpp) and not again in cxx's generated bridge code.
#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include "rust/cxx.h"

namespace vigil_visp {

struct GrayImage;
struct Intrinsics;
struct Matrix4;
struct Correspondence;
struct TrackOutcome;
struct TagCorners;
struct ModelLine;
struct PointFeature;
struct ServoOutput;
struct ServoOptions;

// A vpMbGenericTracker for one monocular camera, with its camera parameters and the image
// buffer it tracks in (refilled from the caller's pixels at every call).
class Tracker {
public:
  explicit Tracker(bool klt);
  ~Tracker();
  Tracker(const Tracker &) = delete;
  Tracker &operator=(const Tracker &) = delete;

  void load_settings(rust::Str path);
  void load_model(rust::Str path);
  Intrinsics intrinsics() const;
  Matrix4 pose() const;
  void init_from_pose(const GrayImage &image, const Matrix4 &c_m_o);
  Matrix4 init_from_points(const GrayImage &image, rust::Slice<const Correspondence> points);
  TrackOutcome track(const GrayImage &image);
  rust::Vec<ModelLine> model_lines() const;

private:
  struct State;
  std::unique_ptr<State> state_;
};

bool klt_available();
std::unique_ptr<Tracker> new_tracker(bool klt);
Matrix4 matrix_from_pose_vector(const std::array<double, 6> &pose);
rust::Vec<TagCorners> detect_apriltags(const GrayImage &image, std::uint32_t family, float decimate);
ServoOutput servo_control_law(rust::Slice<const PointFeature> current, rust::Slice<const PointFeature> desired,
                              std::uint32_t interaction, double gain);
ServoOutput servo_step(rust::Slice<const PointFeature> initial, rust::Slice<const PointFeature> current,
                       rust::Slice<const PointFeature> desired, const ServoOptions &options);

} // namespace vigil_visp
