#include "avslam/frontends/lidar_depth.h"

#include <Eigen/Eigenvalues>
#include <pcl/common/centroid.h>
#include <pcl/common/eigen.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "avslam/core/error.h"

namespace avslam {

Status LidarDepthOptions::Validate() const {
  Validator v("frontend.lidar_depth");
  v.Gt("search_radius_px", search_radius_px, 0.0)
      .Ge("min_points", min_points, 3)
      .Ge("max_points", max_points, min_points)
      .Ge("max_depth_spread_m", max_depth_spread_m, 0.0)
      .Ge("max_depth_spread_rel", max_depth_spread_rel, 0.0)
      .Gt("max_plane_rms_m", max_plane_rms_m, 0.0)
      .Ge("min_plane_extent_m", min_plane_extent_m, 0.0)
      .Gt("max_incidence_deg", max_incidence_deg, 0.0)
      .Lt("max_incidence_deg", max_incidence_deg, 90.0)
      .Gt("min_depth_m", min_depth_m, 0.0)
      .Gt("max_depth_m", max_depth_m, min_depth_m)
      .Ge("range_sigma_m", range_sigma_m, 0.0)
      .Ge("pixel_sigma_px", pixel_sigma_px, 0.0)
      .Gt("max_sigma_m", max_sigma_m, 0.0)
      .Require(up_L.norm() > 0.5, "up_L", up_L.norm(), "must be a non-zero direction")
      .Ge("ground_max_tilt_deg", ground_max_tilt_deg, 0.0)
      .Gt("ground_inlier_m", ground_inlier_m, 0.0)
      .Ge("ground_min_inlier_fraction", ground_min_inlier_fraction, 0.0)
      .Le("ground_min_inlier_fraction", ground_min_inlier_fraction, 1.0)
      .Gt("ground_point_fraction", ground_point_fraction, 0.0)
      .Le("ground_point_fraction", ground_point_fraction, 1.0)
      .Gt("ground_ransac_iterations", ground_ransac_iterations, 0)
      .Gt("ground_ransac_confidence", ground_ransac_confidence, 0.0)
      .Le("ground_ransac_confidence", ground_ransac_confidence, 1.0)
      .Ge("ground_max_samples", ground_max_samples, 3)
      .Gt("max_time_difference_s", max_time_difference_s, 0.0);
  return v.status();
}

const char* DepthFailureName(DepthFailure f) {
  switch (f) {
    case DepthFailure::kNone: return "none";
    case DepthFailure::kNoPoints: return "no_points";
    case DepthFailure::kTooFewPoints: return "too_few_points";
    case DepthFailure::kDepthSpread: return "depth_spread";
    case DepthFailure::kNotPlanar: return "not_planar";
    case DepthFailure::kDegenerate: return "degenerate";
    case DepthFailure::kGrazing: return "grazing";
    case DepthFailure::kOutOfRange: return "out_of_range";
    case DepthFailure::kUncertain: return "uncertain";
    case DepthFailure::kTimeGap: return "time_gap";
  }
  return "unknown";
}

namespace {
constexpr int kNumFailures = static_cast<int>(DepthFailure::kTimeGap) + 1;
}

struct LidarDepthAssociator::Impl {
  PinholeCamera camera;
  Eigen::Isometry3d T_C_L;
  LidarDepthOptions opt;
  double offset_camera_s = 0.0, offset_lidar_s = 0.0;

  // The projected scan.
  TimeNs scan_t_ns = 0;
  bool have_scan = false;
  bool motion_given = false;
  pcl::PointCloud<pcl::PointXYZ> cloud_C;  // projected points, camera frame
  std::vector<float> us, vs;
  std::vector<char> ground;
  int grid_cols = 0, grid_rows = 0;
  double cell = 1.0;
  std::vector<int> cell_start;  // size cols*rows+1
  std::vector<int> order;       // point indices sorted by cell
  // Ground plane n.p + d = 0 in C, n pointing up.
  bool ground_found = false;
  Eigen::Vector3d ground_n = Eigen::Vector3d::Zero();
  double ground_d = 0.0;
  double ground_rms = 0.0;
  int ground_inliers = 0;
  int ground_hypotheses = 0;
  DepthAssociationStats stats;

  void FitGround(const Eigen::Vector3d& up_C, const Eigen::Vector3d& lidar_origin_C);
  DepthAssociation One(const FeatureObservation& o) const;
};

void LidarDepthAssociator::Impl::FitGround(const Eigen::Vector3d& up_C, const Eigen::Vector3d& lidar_origin_C) {
  ground_found = false;
  ground_inliers = 0;
  ground_hypotheses = 0;
  const int n = static_cast<int>(cloud_C.size());
  if (n < 3) return;
  std::mt19937 rng(opt.seed);
  std::vector<int> sample;
  if (n <= opt.ground_max_samples) {
    sample.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) sample[static_cast<std::size_t>(i)] = i;
  } else {
    std::uniform_int_distribution<int> pick(0, n - 1);
    sample.resize(static_cast<std::size_t>(opt.ground_max_samples));
    for (int& s : sample) s = pick(rng);
  }
  auto P = [&](int i) { return cloud_C[static_cast<std::size_t>(i)].getVector3fMap().cast<double>(); };
  // The sampled points once, contiguous, for the RANSAC inlier counts (each
  // hypothesis tests every sample: 200 x 4000 by default).
  const int m = static_cast<int>(sample.size());
  Eigen::Matrix<double, 3, Eigen::Dynamic> S(3, m);
  for (int k = 0; k < m; ++k) S.col(k) = P(sample[static_cast<std::size_t>(k)]);
  const double cos_tilt = std::cos(opt.ground_max_tilt_deg * M_PI / 180.0);
  std::uniform_int_distribution<std::size_t> pick_s(0, sample.size() - 1);
  int best = 0;
  Eigen::Vector3d best_n = Eigen::Vector3d::Zero();
  double best_d = 0.0;
  // Adaptive count: with inlier fraction w, N = log(1 - p) / log(1 - w^3)
  // hypotheses contain an all-inlier sample with probability p.
  int needed = opt.ground_ransac_iterations;
  for (int it = 0; it < needed; ++it) {
    ++ground_hypotheses;
    const Eigen::Vector3d a = S.col(static_cast<Eigen::Index>(pick_s(rng)));
    const Eigen::Vector3d b = S.col(static_cast<Eigen::Index>(pick_s(rng)));
    const Eigen::Vector3d c = S.col(static_cast<Eigen::Index>(pick_s(rng)));
    Eigen::Vector3d nn = (b - a).cross(c - a);
    if (nn.norm() < 1e-6) continue;
    nn.normalize();
    if (nn.dot(up_C) < 0) nn = -nn;
    if (nn.dot(up_C) < cos_tilt) continue;
    const double d = -nn.dot(a);
    if (nn.dot(lidar_origin_C) + d < opt.ground_min_drop_m) continue;  // must lie below the Lidar
    const int cnt = static_cast<int>(
        (((nn.transpose() * S).array() + d).abs() < opt.ground_inlier_m).count());
    if (cnt > best) {
      best = cnt;
      best_n = nn;
      best_d = d;
      const double w3 = std::pow(static_cast<double>(best) / static_cast<double>(m), 3);
      if (opt.ground_ransac_confidence < 1.0 && w3 > 0.0) {
        const double n_needed =
            w3 >= 1.0 ? 1.0 : std::log(1.0 - opt.ground_ransac_confidence) / std::log(1.0 - w3);
        needed = static_cast<int>(std::min<double>(opt.ground_ransac_iterations, std::ceil(n_needed)));
      }
    }
  }
  if (best < 3 || best < opt.ground_min_inlier_fraction * static_cast<double>(sample.size())) return;
  // Least-squares refinement on all inliers of the whole projected scan.
  std::vector<int> inl;
  for (int i = 0; i < n; ++i)
    if (std::abs(best_n.dot(P(i)) + best_d) < opt.ground_inlier_m) inl.push_back(i);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  Eigen::Vector4d centroid = Eigen::Vector4d::Zero();
  if (pcl::computeMeanAndCovarianceMatrix(cloud_C, inl, cov, centroid) < 3) return;
  double eval = 0.0;
  Eigen::Vector3d evec = Eigen::Vector3d::UnitZ();
  pcl::eigen33(cov, eval, evec);
  Eigen::Vector3d nn = evec.normalized();
  if (nn.dot(up_C) < 0) nn = -nn;
  if (nn.dot(up_C) < cos_tilt) return;
  ground_n = nn;
  ground_d = -nn.dot(centroid.head<3>());
  ground_rms = std::sqrt(std::max(0.0, eval));
  ground_found = true;
  ground_inliers = 0;
  for (int i = 0; i < n; ++i) {
    const bool g = std::abs(ground_n.dot(P(i)) + ground_d) < opt.ground_inlier_m;
    ground[static_cast<std::size_t>(i)] = g;
    ground_inliers += g;
  }
}

DepthAssociation LidarDepthAssociator::Impl::One(const FeatureObservation& o) const {
  DepthAssociation r;
  r.id = o.id;
  // Neighbours in the image, nearest first.
  const double rad2 = opt.search_radius_px * opt.search_radius_px;
  const int cx = static_cast<int>(std::floor((o.u + 0.5) / cell)), cy = static_cast<int>(std::floor((o.v + 0.5) / cell));
  std::vector<std::pair<float, int>> nb;
  for (int y = std::max(0, cy - 1); y <= std::min(grid_rows - 1, cy + 1); ++y)
    for (int x = std::max(0, cx - 1); x <= std::min(grid_cols - 1, cx + 1); ++x) {
      const int c = y * grid_cols + x;
      for (int k = cell_start[static_cast<std::size_t>(c)]; k < cell_start[static_cast<std::size_t>(c) + 1]; ++k) {
        const int i = order[static_cast<std::size_t>(k)];
        const double du = us[static_cast<std::size_t>(i)] - o.u, dv = vs[static_cast<std::size_t>(i)] - o.v;
        const double d2 = du * du + dv * dv;
        if (d2 <= rad2) nb.emplace_back(static_cast<float>(d2), i);
      }
    }
  if (nb.empty()) {
    r.failure = DepthFailure::kNoPoints;
    return r;
  }
  if (static_cast<int>(nb.size()) > opt.max_points) {
    std::nth_element(nb.begin(), nb.begin() + opt.max_points, nb.end());
    nb.resize(static_cast<std::size_t>(opt.max_points));
  }
  r.num_points = static_cast<int>(nb.size());
  if (r.num_points < opt.min_points) {
    r.failure = DepthFailure::kTooFewPoints;
    return r;
  }
  const Eigen::Vector3d ray = camera.Bearing(Eigen::Vector2d(o.u, o.v));  // unit, z > 0
  std::vector<int> idx;
  std::vector<double> z;
  idx.reserve(nb.size());
  int n_ground = 0;
  for (const auto& p : nb) {
    idx.push_back(p.second);
    z.push_back(cloud_C[static_cast<std::size_t>(p.second)].z);
    n_ground += ground[static_cast<std::size_t>(p.second)];
  }
  std::vector<double> zs = z;
  std::nth_element(zs.begin(), zs.begin() + zs.size() / 2, zs.end());
  const double z_med = zs[zs.size() / 2];
  const auto [zmin_it, zmax_it] = std::minmax_element(z.begin(), z.end());
  const double spread = *zmax_it - *zmin_it;
  const double allowed = opt.max_depth_spread_m + opt.max_depth_spread_rel * z_med;
  const double cos_max = std::cos(opt.max_incidence_deg * M_PI / 180.0);
  const double N = static_cast<double>(idx.size());

  // Depth change on the plane (n, offset: n.p = offset) for a pixel_sigma_px
  // shift of the feature in u and in v.
  auto pixel_term2 = [&](const Eigen::Vector3d& n, double offset, double depth) {
    if (opt.pixel_sigma_px <= 0.0) return 0.0;
    double var = 0.0;
    for (const Eigen::Vector2d& d : {Eigen::Vector2d(opt.pixel_sigma_px, 0.0), Eigen::Vector2d(0.0, opt.pixel_sigma_px)}) {
      const Eigen::Vector3d r2 = camera.Bearing(Eigen::Vector2d(o.u, o.v) + d);
      const double den = n.dot(r2);
      if (std::abs(den) < 1e-9) return std::numeric_limits<double>::infinity();
      const double dd = offset / den * r2.z() - depth;
      var += dd * dd;
    }
    return var;
  };
  auto finish = [&](double depth, double sigma, bool from_ground) {
    if (!(depth >= opt.min_depth_m && depth <= opt.max_depth_m) ||
        depth < *zmin_it - allowed || depth > *zmax_it + allowed) {
      r.failure = DepthFailure::kOutOfRange;
      return r;
    }
    if (!(sigma <= opt.max_sigma_m)) {
      r.failure = DepthFailure::kUncertain;
      return r;
    }
    r.failure = DepthFailure::kNone;
    r.depth_m = depth;
    r.sigma_m = sigma;
    r.from_ground = from_ground;
    return r;
  };

  // Ground case: the scan-wide plane, reliable where rings are sparse.
  if (ground_found && opt.use_ground_plane && n_ground >= opt.ground_point_fraction * N) {
    const double cos_inc = std::abs(ground_n.dot(ray));
    if (cos_inc < cos_max) {
      r.failure = DepthFailure::kGrazing;
      return r;
    }
    const double lam = -ground_d / ground_n.dot(ray);
    if (!(lam > 0.0)) {
      r.failure = DepthFailure::kOutOfRange;
      return r;
    }
    const double depth = lam * ray.z();
    // The plane's own parameters are fitted to thousands of points; what
    // limits it is how well one plane models the ground here: its rms.
    const double s_perp = std::max(ground_rms, opt.range_sigma_m);
    const double s_plane = s_perp / cos_inc * ray.z();
    const double sigma = std::sqrt(s_plane * s_plane + pixel_term2(ground_n, -ground_d, depth));
    return finish(depth, sigma, true);
  }

  // Local plane (LIMO, Sec. III-B): PCA of the neighbourhood.
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  Eigen::Vector4d centroid = Eigen::Vector4d::Zero();
  pcl::computeMeanAndCovarianceMatrix(cloud_C, idx, cov, centroid);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0.0);  // increasing
  const double rms = std::sqrt(ev(0)), extent = std::sqrt(ev(1));
  if (rms > opt.max_plane_rms_m) {
    r.failure = spread > allowed ? DepthFailure::kDepthSpread : DepthFailure::kNotPlanar;
    return r;
  }
  if (spread > allowed && rms > 0.5 * opt.max_plane_rms_m) {
    r.failure = DepthFailure::kDepthSpread;
    return r;
  }
  if (extent < opt.min_plane_extent_m) {
    r.failure = DepthFailure::kDegenerate;
    return r;
  }
  const Eigen::Vector3d n = es.eigenvectors().col(0);
  const Eigen::Vector3d c = centroid.head<3>();
  const double cos_inc = std::abs(n.dot(ray));
  if (cos_inc < cos_max) {
    r.failure = DepthFailure::kGrazing;
    return r;
  }
  const double lam = n.dot(c) / n.dot(ray);
  if (!(lam > 0.0)) {
    r.failure = DepthFailure::kOutOfRange;
    return r;
  }
  const double depth = lam * ray.z();
  // Perpendicular uncertainty of the plane at the intersection: the centroid's
  // offset (rms / sqrt(N)) and the normal's tilt (rms / (extent sqrt(N))) times
  // the distance from the centroid; the range noise bounds rms from below.
  const double e = (lam * ray - c).norm();
  const double s = std::max(rms, opt.range_sigma_m);
  const double s_perp = s / std::sqrt(N) * std::sqrt(1.0 + e * e / std::max(extent * extent, 1e-6));
  const double s_plane = s_perp / cos_inc * ray.z();
  const double sigma = std::sqrt(s_plane * s_plane + pixel_term2(n, n.dot(c), depth));
  return finish(depth, sigma, false);
}

LidarDepthAssociator::LidarDepthAssociator(const PinholeCamera& camera, const Eigen::Isometry3d& T_C_L,
                                           const LidarDepthOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.Validate().ThrowIfError();
  if (camera.width <= 0 || camera.height <= 0 || !(camera.fx > 0) || !(camera.fy > 0))
    throw ConfigError("frontend.lidar_depth: camera without size or focal length");
  impl_->camera = camera;
  impl_->T_C_L = T_C_L;
  impl_->opt = options;
  impl_->opt.up_L.normalize();
}

LidarDepthAssociator::LidarDepthAssociator(const Calibration& calib, const LidarDepthOptions& options)
    : LidarDepthAssociator(calib.camera, calib.T_C_L(), options) {
  impl_->offset_camera_s = calib.time_offset_camera_s;
  impl_->offset_lidar_s = calib.time_offset_lidar_s;
}

LidarDepthAssociator::~LidarDepthAssociator() = default;

void LidarDepthAssociator::SetScan(const LidarScan& scan, const Eigen::Isometry3d& T_Cimg_Cscan) {
  Impl& m = *impl_;
  const Eigen::Isometry3d T = T_Cimg_Cscan * m.T_C_L;
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  m.scan_t_ns = scan.t_ns;
  m.have_scan = true;
  m.motion_given = !T_Cimg_Cscan.matrix().isIdentity(0.0);
  m.cloud_C.clear();
  m.us.clear();
  m.vs.clear();
  m.cloud_C.reserve(scan.points.size() / 3);
  const PinholeCamera& cam = m.camera;
  const float zmin = static_cast<float>(m.opt.min_depth_m);
  const float w = static_cast<float>(cam.width) - 0.5f, h = static_cast<float>(cam.height) - 0.5f;
  for (const Eigen::Vector4f& p : scan.points) {
    const Eigen::Vector3f pc = R * p.head<3>() + t;
    if (!(pc.z() > zmin)) continue;
    const double x = pc.x() / pc.z(), y = pc.y() / pc.z();
    if (std::abs(x) > 3.0 || std::abs(y) > 3.0) continue;  // far outside any field of view
    const Eigen::Vector2d xd = cam.Distort(Eigen::Vector2d(x, y));
    const float u = static_cast<float>(cam.fx * xd.x() + cam.cx), v = static_cast<float>(cam.fy * xd.y() + cam.cy);
    if (!(u >= -0.5f && v >= -0.5f && u < w && v < h)) continue;
    m.cloud_C.push_back(pcl::PointXYZ(pc.x(), pc.y(), pc.z()));
    m.us.push_back(u);
    m.vs.push_back(v);
  }
  const int n = static_cast<int>(m.cloud_C.size());
  m.ground.assign(static_cast<std::size_t>(n), 0);
  // Projected grid (a counting sort by cell): radius search touches 3x3 cells.
  m.cell = std::max(1.0, m.opt.search_radius_px);
  m.grid_cols = static_cast<int>(std::ceil(cam.width / m.cell)) + 1;
  m.grid_rows = static_cast<int>(std::ceil(cam.height / m.cell)) + 1;
  const std::size_t ncell = static_cast<std::size_t>(m.grid_cols) * m.grid_rows;
  m.cell_start.assign(ncell + 1, 0);
  std::vector<int> cell_of(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const int cx = std::clamp(static_cast<int>((m.us[static_cast<std::size_t>(i)] + 0.5f) / m.cell), 0, m.grid_cols - 1);
    const int cy = std::clamp(static_cast<int>((m.vs[static_cast<std::size_t>(i)] + 0.5f) / m.cell), 0, m.grid_rows - 1);
    cell_of[static_cast<std::size_t>(i)] = cy * m.grid_cols + cx;
    ++m.cell_start[static_cast<std::size_t>(cell_of[static_cast<std::size_t>(i)]) + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) m.cell_start[c + 1] += m.cell_start[c];
  m.order.assign(static_cast<std::size_t>(n), 0);
  std::vector<int> fill(m.cell_start.begin(), m.cell_start.end() - 1);
  for (int i = 0; i < n; ++i) m.order[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of[static_cast<std::size_t>(i)])]++)] = i;

  if (m.opt.use_ground_plane) {
    m.FitGround(T.linear() * m.opt.up_L, T.translation());
  } else {
    m.ground_found = false;
  }
  m.stats = DepthAssociationStats();
  m.stats.scan_points = static_cast<int>(scan.points.size());
  m.stats.projected_points = n;
  m.stats.ground_found = m.ground_found;
  if (m.ground_found) m.stats.ground_plane_C << m.ground_n, m.ground_d;
  m.stats.ground_inliers = m.ground_inliers;
  m.stats.ground_hypotheses = m.ground_hypotheses;
}

std::vector<DepthAssociation> LidarDepthAssociator::Associate(const FeatureFrame& frame) {
  Impl& m = *impl_;
  AVSLAM_CHECK(m.have_scan) << "LidarDepthAssociator::Associate before SetScan";
  m.stats.features = static_cast<int>(frame.observations.size());
  m.stats.with_depth = 0;
  m.stats.ground_depths = 0;
  m.stats.failures.assign(kNumFailures, 0);
  std::vector<DepthAssociation> out;
  out.reserve(frame.observations.size());
  const double dt = (NsToSec(frame.t_ns) + m.offset_camera_s) - (NsToSec(m.scan_t_ns) + m.offset_lidar_s);
  const bool gap = !m.motion_given && std::abs(dt) > m.opt.max_time_difference_s;
  for (const FeatureObservation& o : frame.observations) {
    DepthAssociation r;
    if (gap) {
      r.id = o.id;
      r.failure = DepthFailure::kTimeGap;
    } else {
      r = m.One(o);
    }
    ++m.stats.failures[static_cast<std::size_t>(r.failure)];
    if (r.ok()) {
      ++m.stats.with_depth;
      m.stats.ground_depths += r.from_ground;
    }
    out.push_back(r);
  }
  return out;
}

std::vector<DepthAssociation> LidarDepthAssociator::Associate(const FeatureFrame& frame, const LidarScan& scan,
                                                              const Eigen::Isometry3d& T_Cimg_Cscan) {
  SetScan(scan, T_Cimg_Cscan);
  return Associate(frame);
}

const DepthAssociationStats& LidarDepthAssociator::stats() const { return impl_->stats; }

std::vector<FeatureDepth> LidarDepthAssociator::ToFeatureDepths(const std::vector<DepthAssociation>& results) {
  std::vector<FeatureDepth> out;
  for (const DepthAssociation& r : results) {
    if (!r.ok()) continue;
    FeatureDepth d;
    d.id = r.id;
    d.depth_m = r.depth_m;
    d.sigma_m = r.sigma_m;
    out.push_back(d);
  }
  return out;
}

}  // namespace avslam
