#include "avslam/frontends/pipeline.h"

#include <nlohmann/json.hpp>

#include "avslam/core/json_util.h"

namespace avslam {

// One list of fields per struct, used for to_json, from_json and the
// known-keys check (so the three cannot disagree).
#define AVSLAM_TRACKER_FIELDS(X)                                                                          \
  X(max_features) X(grid_cols) X(grid_rows) X(min_distance_px) X(quality_level) X(block_size) X(border_px) \
  X(subpixel_refine) X(lk_window_px) X(lk_pyramid_levels) X(lk_max_iterations) X(lk_epsilon)               \
  X(fb_threshold_px) X(ransac) X(calibrated) X(ransac_threshold_px) X(ransac_confidence)                    \
  X(keyframe_parallax_px) X(keyframe_min_tracked_ratio) X(keyframe_min_tracks) X(stereo)                   \
  X(stereo_max_row_error_px) X(stereo_min_disparity_px) X(stereo_max_disparity_px) X(stereo_pyramid_levels) \
  X(stereo_fb_threshold_px) X(first_id)

#define AVSLAM_DEPTH_FIELDS(X)                                                                          \
  X(search_radius_px) X(min_points) X(max_points) X(max_depth_spread_m) X(max_depth_spread_rel)          \
  X(max_plane_rms_m) X(min_plane_extent_m) X(max_incidence_deg) X(min_depth_m) X(max_depth_m)            \
  X(range_sigma_m) X(pixel_sigma_px) X(max_sigma_m) X(use_ground_plane) X(ground_max_tilt_deg) X(ground_inlier_m)          \
  X(ground_min_inlier_fraction) X(ground_min_drop_m) X(ground_point_fraction) X(ground_ransac_iterations) X(ground_ransac_confidence) \
  X(ground_max_samples) X(seed) X(max_time_difference_s)

#define AVSLAM_TO_JSON(f) j[#f] = o.f;
#define AVSLAM_FROM_JSON(f) ReadOptional(j, #f, &o.f, section);
#define AVSLAM_KEY(f) #f,

void to_json(nlohmann::json& j, const FeatureTrackerOptions& o) {
  j = nlohmann::json::object();
  AVSLAM_TRACKER_FIELDS(AVSLAM_TO_JSON)
}

void from_json(const nlohmann::json& j, FeatureTrackerOptions& o) {
  const std::string section = "frontend.tracker";
  RejectUnknownKeys(j, {AVSLAM_TRACKER_FIELDS(AVSLAM_KEY)}, section);
  AVSLAM_TRACKER_FIELDS(AVSLAM_FROM_JSON)
}

void to_json(nlohmann::json& j, const LidarDepthOptions& o) {
  j = nlohmann::json::object();
  AVSLAM_DEPTH_FIELDS(AVSLAM_TO_JSON)
  j["up_L"] = {o.up_L.x(), o.up_L.y(), o.up_L.z()};
}

void from_json(const nlohmann::json& j, LidarDepthOptions& o) {
  const std::string section = "frontend.lidar_depth";
  RejectUnknownKeys(j, {AVSLAM_DEPTH_FIELDS(AVSLAM_KEY) "up_L"}, section);
  AVSLAM_DEPTH_FIELDS(AVSLAM_FROM_JSON)
  if (j.contains("up_L")) {
    std::vector<double> v;
    ReadOptional(j, "up_L", &v, section);
    if (v.size() != 3) throw ConfigError(section + ".up_L: need 3 numbers, got " + std::to_string(v.size()));
    o.up_L = Eigen::Vector3d(v[0], v[1], v[2]);
  }
}

#undef AVSLAM_TO_JSON
#undef AVSLAM_FROM_JSON
#undef AVSLAM_KEY
#undef AVSLAM_TRACKER_FIELDS
#undef AVSLAM_DEPTH_FIELDS

void to_json(nlohmann::json& j, const FrontendOptions& o) {
  j = nlohmann::json::object();
  j["tracker"] = o.tracker;
  j["lidar_depth"] = o.lidar_depth;
  j["use_lidar_depth"] = o.use_lidar_depth;
}

void from_json(const nlohmann::json& j, FrontendOptions& o) {
  RejectUnknownKeys(j, {"tracker", "lidar_depth", "use_lidar_depth"}, "frontend");
  if (j.contains("tracker")) from_json(j.at("tracker"), o.tracker);
  if (j.contains("lidar_depth")) from_json(j.at("lidar_depth"), o.lidar_depth);
  ReadOptional(j, "use_lidar_depth", &o.use_lidar_depth, "frontend");
}

Status FrontendOptions::Validate() const {
  Validator v("");
  v.Merge(tracker.Validate()).Merge(lidar_depth.Validate());
  return v.status();
}

FrontendPipeline::FrontendPipeline(const Calibration& calib, const FrontendOptions& options)
    : options_(options), tracker_(calib.camera, options.tracker), depth_(calib, options.lidar_depth) {}

FrontendFrame FrontendPipeline::Process(TimeNs t_ns, const GrayImageView& left, const LidarScan* scan,
                                        const Eigen::Isometry3d& T_Cimg_Cscan, const GrayImageView* right) {
  TrackerOutput out = right ? tracker_.Track(t_ns, left, *right) : tracker_.Track(t_ns, left);
  FrontendFrame f;
  f.features = std::move(out.frame);
  f.bearings = std::move(out.bearings);
  f.tracker_stats = out.stats;
  f.keyframe = out.keyframe;
  if (scan && options_.use_lidar_depth) {
    f.depth_attempted = true;
    f.depths = LidarDepthAssociator::ToFeatureDepths(depth_.Associate(f.features, *scan, T_Cimg_Cscan));
    f.depth_stats = depth_.stats();
  }
  return f;
}

}  // namespace avslam
