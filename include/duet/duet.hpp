#pragma once

/// @file
/// @brief The umbrella header: includes every public header of duet.

#include <duet/core/concepts.hpp>
#include <duet/core/error.hpp>
#include <duet/core/progress.hpp>
#include <duet/core/random.hpp>
#include <duet/core/recording.hpp>
#include <duet/core/types.hpp>
#include <duet/data/arm_mirroring.hpp>
#include <duet/data/defense.hpp>
#include <duet/data/manifolds.hpp>
#include <duet/data/yoga.hpp>
#include <duet/expand/knn_expander.hpp>
#include <duet/filter/body_frame.hpp>
#include <duet/io/hhi.hpp>
#include <duet/expand/linear_expander.hpp>
#include <duet/expand/neighbor_projector.hpp>
#include <duet/map/esn.hpp>
#include <duet/map/linear.hpp>
#include <duet/map/mlp.hpp>
#include <duet/map/windowed.hpp>
#include <duet/model/baselines.hpp>
#include <duet/model/evaluation.hpp>
#include <duet/model/interaction_model.hpp>
#include <duet/model/session.hpp>
#include <duet/reduce/isomap.hpp>
#include <duet/reduce/lle.hpp>
#include <duet/reduce/manifold_sculpting.hpp>
#include <duet/reduce/neighborhood_choice.hpp>
#include <duet/reduce/pca.hpp>
#include <duet/reduce/quality.hpp>
#include <duet/robot/nao.hpp>
#include <duet/version.hpp>
