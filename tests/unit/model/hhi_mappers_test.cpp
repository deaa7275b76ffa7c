// The nonlinear mappers on real two-person recordings (../shared/data/hhi): learning from one
// recording of a pair and answering that pair's other recording, in each person's body
// frame, Windowed<Mlp> and Esn must beat the responder's mean pose averaged over the four
// interactions. (Across people, leave one pair out, no thesis mapper beats the mean pose;
// examples/compare_mappers.cpp prints those tables.)
#include <duet/expand/knn_expander.hpp>
#include <duet/filter/body_frame.hpp>
#include <duet/io/hhi.hpp>
#include <duet/map/esn.hpp>
#include <duet/map/linear.hpp>
#include <duet/map/mlp.hpp>
#include <duet/map/windowed.hpp>
#include <duet/model/baselines.hpp>
#include <duet/model/interaction_model.hpp>
#include <duet/reduce/pca.hpp>

#include <support/reference_data.hpp>
#include <support/support.hpp>

#include <array>
#include <map>
#include <string>
#include <vector>

namespace hhi_mappers_test {
namespace {

constexpr duet::Index scored_from = 9;  // once a window of 10 is full

template <class Mapper>
double pair_error(const duet::Demonstration& train, const duet::Demonstration& test,
                  Mapper mapper) {
  duet::InteractionModel model{duet::Pca{{.dimension = 6}}, std::move(mapper),
                               duet::KnnExpander{}};
  model.learn(train);
  return duet::mean_joint_distance(model.respond(test.user).frames, test.responder.frames,
                                   scored_from);
}

TEST(HhiMappersTest, WithinAPairMlpAndEsnBeatTheMeanPose) {
  const std::filesystem::path folder = support::reference_data("hhi/data4");
  DUET_REQUIRE_REFERENCE_DATA(folder);
  // Per interaction: the mean over folds (pair × which recording trains × direction).
  enum { MeanPose, Mlp, Esn, Columns };
  std::map<std::string, std::array<double, Columns>> sum;
  std::map<std::string, int> folds;
  std::map<std::pair<std::string, int>, std::vector<duet::HhiRecording>> pairs;
  for (const duet::HhiRecording& r : duet::hhi_catalogue(folder))
    pairs[{r.interaction, r.pair}].push_back(r);
  for (const auto& [key, recordings] : pairs) {
    if (recordings.size() != 2) continue;
    for (duet::HhiDirection direction :
         {duet::HhiDirection::User1ToUser2, duet::HhiDirection::User2ToUser1}) {
      std::array<duet::Demonstration, 2> demos;
      for (std::size_t i = 0; i < 2; ++i)
        demos[i] = duet::to_body_frame(
            duet::read_hhi(recordings[i], direction, {.truncated = duet::HhiTruncated::Drop}));
      for (std::size_t train = 0; train < 2; ++train) {
        const duet::Demonstration& a = demos[train];
        const duet::Demonstration& b = demos[1 - train];
        // A 44-frame take (the truncated recording) is too short to learn a window from.
        if (a.user.size() < 100) continue;
        const duet::Matrix mean =
            duet::mean_responder_pose(std::span(&a, 1)).replicate(1, b.responder.size());
        auto& s = sum[key.first];
        s[MeanPose] += duet::mean_joint_distance(mean, b.responder.frames, scored_from);
        s[Mlp] += pair_error(a, b, duet::Windowed<duet::Mlp>{{.window = 10}});
        s[Esn] += pair_error(a, b, duet::Esn{});
        ++folds[key.first];
      }
    }
  }
  ASSERT_EQ(sum.size(), 4u) << "expected waving, shaking, rocket and parachute";
  std::array<double, Columns> average{};
  for (const auto& [interaction, s] : sum) {
    for (int c = 0; c < Columns; ++c)
      average[static_cast<std::size_t>(c)] += s[static_cast<std::size_t>(c)] / folds[interaction] / 4.0;
    ::testing::Test::RecordProperty(interaction + "_mlp_ratio", std::to_string(s[Mlp] / s[MeanPose]));
    ::testing::Test::RecordProperty(interaction + "_esn_ratio", std::to_string(s[Esn] / s[MeanPose]));
  }
  ::testing::Test::RecordProperty("mean_pose_mm", std::to_string(average[MeanPose]));
  ::testing::Test::RecordProperty("mlp_ratio", std::to_string(average[Mlp] / average[MeanPose]));
  ::testing::Test::RecordProperty("esn_ratio", std::to_string(average[Esn] / average[MeanPose]));
  // numpy equivalents reach 0.86× (MLP) and 0.85× (ESN) of the mean pose (issue 4).
  EXPECT_LT(average[Mlp], average[MeanPose]);
  EXPECT_LT(average[Esn], average[MeanPose]);
}

}  // namespace
}  // namespace hhi_mappers_test
