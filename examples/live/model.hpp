#pragma once

// The main example's model (examples/arm_mirroring.cpp: same data, same settings), shared by
// the live server, the client's in-process server and the live-server test.
#include <duet/data/arm_mirroring.hpp>
#include <duet/expand/knn_expander.hpp>
#include <duet/map/linear.hpp>
#include <duet/map/windowed.hpp>
#include <duet/model/interaction_model.hpp>
#include <duet/reduce/pca.hpp>
#include <duet/robot/kinect.hpp>

#include <cstdint>

namespace duet_live {

/// The arm-mirroring model: PCA posture spaces (97% of the variance), a linear mapper over a
/// sliding window, a kd-tree expander with k = 8.
using ArmMirroringModel =
    duet::InteractionModel<duet::Pca, duet::Windowed<duet::Linear>, duet::KnnExpander>;

/// Learns the arm-mirroring model from the synthetic demonstration drawn from `seed`.
inline ArmMirroringModel learn_arm_mirroring(std::uint64_t seed = 7, duet::Index window = 10) {
  ArmMirroringModel model{
      duet::Pca{},
      duet::Windowed<duet::Linear>{{.window = window}, duet::Linear{{.ridge = 1e-4}}},
      duet::KnnExpander{{.k = 8}}};
  model.learn(duet::arm_mirroring({.seed = seed}));
  return model;
}

/// The selection that fills the arm-mirroring user frame (the 24 kinect_angle_channels()).
inline duet::KinectSelection arm_mirroring_selection() {
  return duet::KinectSelection::from_channel_names(duet::kinect_angle_channels());
}

}  // namespace duet_live
