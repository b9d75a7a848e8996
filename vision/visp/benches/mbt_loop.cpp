// The baseline for benches/mbt.rs: ViSP's model-based tracker on mbt/cube in a plain C++ loop,
// with the same work per frame as vigil-visp's MbtTracker::track (track, then
// computeCurrentProjectionError), on frames loaded beforehand.
//
// usage: mbt_loop SETTINGS MODEL POSE_FILE FRAME_PATTERN FRAMES KLT(0|1) PASSES
// prints: "elapsed_ns N passes P frames F" (initialisation + tracking, all passes).

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <visp3/core/vpImage.h>
#include <visp3/core/vpPoseVector.h>
#include <visp3/io/vpImageIo.h>
#include <visp3/mbt/vpMbGenericTracker.h>

int main(int argc, char **argv) {
  if (argc != 8) {
    std::cerr << "usage: mbt_loop SETTINGS MODEL POSE_FILE FRAME_PATTERN FRAMES KLT PASSES\n";
    return 2;
  }
  const std::string settings = argv[1], model = argv[2], pose_file = argv[3], pattern = argv[4];
  const int frames = std::atoi(argv[5]), klt = std::atoi(argv[6]), passes = std::atoi(argv[7]);

  std::vector<vpImage<unsigned char>> images(frames);
  std::vector<char> name(pattern.size() + 32);
  for (int k = 0; k < frames; ++k) {
    std::snprintf(name.data(), name.size(), pattern.c_str(), k);
    vpImageIo::read(images[k], name.data());
  }
  double p[6];
  std::ifstream in(pose_file);
  for (double &v : p)
    in >> v;
  const vpHomogeneousMatrix c_m_o_init(vpPoseVector(p[0], p[1], p[2], p[3], p[4], p[5]));

  std::chrono::nanoseconds elapsed{0};
  double checksum = 0;
  for (int pass = 0; pass < passes; ++pass) {
    vpMbGenericTracker tracker(1, klt ? (vpMbGenericTracker::EDGE_TRACKER | vpMbGenericTracker::KLT_TRACKER)
                                      : vpMbGenericTracker::EDGE_TRACKER);
    tracker.loadConfigFile(settings, false);
    tracker.loadModel(model, false);
    vpCameraParameters cam;
    tracker.getCameraParameters(cam);
    const auto start = std::chrono::steady_clock::now();
    tracker.initFromPose(images[0], c_m_o_init);
    for (const vpImage<unsigned char> &I : images) {
      try {
        tracker.track(I);
      } catch (const vpException &) {
      }
      vpHomogeneousMatrix c_m_o;
      tracker.getPose(c_m_o);
      checksum += tracker.computeCurrentProjectionError(I, c_m_o, cam);
    }
    elapsed += std::chrono::steady_clock::now() - start;
  }
  std::cout << "elapsed_ns " << elapsed.count() << " passes " << passes << " frames " << frames
            << " mean_projection_error " << checksum / (double(passes) * frames) << std::endl;
  return 0;
}
