#include "reports/ortho_render.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include <opencv2/imgproc.hpp>

#include "reports/uses.hpp"
#include "robot/error.hpp"

namespace gaitcoach::reports::render {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Rays start this far behind the camera's target plane, outside anything worth drawing.
constexpr double kRayStart_m = 100.0;

struct Hit {
  double t = kInf;
  Eigen::Vector3d normal_local = Eigen::Vector3d::UnitZ();
};

void keep_nearer(Hit& best, double t, const Eigen::Vector3d& n) {
  if (t > 0.0 && t < best.t) best = {t, n};
}

Hit hit_box(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& half) {
  double t_near = -kInf, t_far = kInf;
  int axis = 0;
  double sign = 1.0;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-12) {
      if (std::abs(o[k]) > half[k]) return {};
      continue;
    }
    double t1 = (-half[k] - o[k]) / d[k];
    double t2 = (half[k] - o[k]) / d[k];
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > t_near) {
      t_near = t1;
      axis = k;
      sign = d[k] > 0.0 ? -1.0 : 1.0;
    }
    t_far = std::min(t_far, t2);
  }
  if (t_near > t_far || t_far <= 0.0) return {};
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  n[axis] = sign;
  return {t_near, n};
}

void hit_sphere(Hit& best, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                const Eigen::Vector3d& centre, double r) {
  const Eigen::Vector3d oc = o - centre;
  const double b = oc.dot(d);
  const double c = oc.squaredNorm() - r * r;
  const double disc = b * b - c;
  if (disc < 0.0) return;
  const double t = -b - std::sqrt(disc);
  keep_nearer(best, t, (oc + t * d) / r);
}

// The side of a cylinder of radius r along z, |z| <= half_length.
void hit_tube(Hit& best, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r,
              double half_length) {
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a < 1e-18) return;
  const double b = o.x() * d.x() + o.y() * d.y();
  const double c = o.x() * o.x() + o.y() * o.y() - r * r;
  const double disc = b * b - a * c;
  if (disc < 0.0) return;
  const double t = (-b - std::sqrt(disc)) / a;
  const Eigen::Vector3d p = o + t * d;
  if (std::abs(p.z()) <= half_length) keep_nearer(best, t, Eigen::Vector3d(p.x(), p.y(), 0.0) / r);
}

void hit_disc(Hit& best, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r, double z,
              double normal_z) {
  if (std::abs(d.z()) < 1e-12) return;
  const double t = (z - o.z()) / d.z();
  const Eigen::Vector3d p = o + t * d;
  if (p.x() * p.x() + p.y() * p.y() <= r * r) keep_nearer(best, t, {0.0, 0.0, normal_z});
}

Hit intersect(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  Hit best;
  switch (s.kind) {
    case Shape::Kind::kBox:
      return hit_box(o, d, s.box_size_m / 2.0);
    case Shape::Kind::kSphere:
      hit_sphere(best, o, d, Eigen::Vector3d::Zero(), s.radius_m);
      return best;
    case Shape::Kind::kCapsule: {
      const double h = s.length_m / 2.0;
      hit_tube(best, o, d, s.radius_m, h);
      hit_sphere(best, o, d, {0.0, 0.0, h}, s.radius_m);
      hit_sphere(best, o, d, {0.0, 0.0, -h}, s.radius_m);
      return best;
    }
    case Shape::Kind::kCylinder: {
      const double h = s.length_m / 2.0;
      hit_tube(best, o, d, s.radius_m, h);
      hit_disc(best, o, d, s.radius_m, h, 1.0);
      hit_disc(best, o, d, s.radius_m, -h, -1.0);
      return best;
    }
  }
  return best;
}

Eigen::Vector3d local_half_extent(const Shape& s) {
  switch (s.kind) {
    case Shape::Kind::kBox:
      return s.box_size_m / 2.0;
    case Shape::Kind::kSphere:
      return Eigen::Vector3d::Constant(s.radius_m);
    case Shape::Kind::kCapsule:
      return {s.radius_m, s.radius_m, s.length_m / 2.0 + s.radius_m};
    case Shape::Kind::kCylinder:
      return {s.radius_m, s.radius_m, s.length_m / 2.0};
  }
  return Eigen::Vector3d::Zero();
}

void check_shape(const Shape& s, std::size_t index) {
  const std::string where = "render: shape " + std::to_string(index);
  if (!s.pose.matrix().allFinite()) throw InputError(where + " has a non-finite pose");
  auto bad = [](double v) { return !std::isfinite(v) || v < 0.0; };
  if (s.kind == Shape::Kind::kBox) {
    if (bad(s.box_size_m.x()) || bad(s.box_size_m.y()) || bad(s.box_size_m.z())) {
      throw InputError(where + " (a box) has a negative or non-finite size");
    }
  } else if (bad(s.radius_m) || bad(s.length_m)) {
    throw InputError(where + " has a negative or non-finite radius or length");
  }
}

cv::Vec3d to_vec(const cv::Scalar& c) {
  return {c[0], c[1], c[2]};
}

}  // namespace

Camera Camera::side(const Eigen::Vector3d& target_m, double elevation_rad, double px_per_m,
                    int width_px, int height_px) {
  Camera c;
  c.target_m = target_m;
  const double ce = std::cos(elevation_rad), se = std::sin(elevation_rad);
  c.forward = Eigen::Vector3d(0.0, ce, -se);
  c.up = Eigen::Vector3d(0.0, se, ce);
  c.px_per_m = px_per_m;
  c.width_px = width_px;
  c.height_px = height_px;
  return c;
}

Camera Camera::front(const Eigen::Vector3d& target_m, double elevation_rad, double px_per_m,
                     int width_px, int height_px) {
  Camera c;
  c.target_m = target_m;
  const double ce = std::cos(elevation_rad), se = std::sin(elevation_rad);
  c.forward = Eigen::Vector3d(-ce, 0.0, -se);
  c.up = Eigen::Vector3d(-se, 0.0, ce);
  c.px_per_m = px_per_m;
  c.width_px = width_px;
  c.height_px = height_px;
  return c;
}

cv::Point2d Camera::project(const Eigen::Vector3d& p_m) const {
  const Eigen::Vector3d v = p_m - target_m;
  return {width_px / 2.0 + px_per_m * v.dot(right()), height_px / 2.0 - px_per_m * v.dot(up)};
}

cv::Mat render(const std::vector<Shape>& shapes, const Camera& camera, const RenderStyle& style) {
  if (camera.width_px < 1 || camera.height_px < 1 || !(camera.px_per_m > 0.0) ||
      !std::isfinite(camera.px_per_m)) {
    throw InputError("render: the camera needs a positive image size and scale");
  }
  if (!camera.target_m.allFinite()) throw InputError("render: the camera target is not finite");
  for (std::size_t i = 0; i < shapes.size(); ++i) check_shape(shapes[i], i);

  const int ss = std::clamp(style.supersample, 1, 4);
  Camera cam = camera;
  cam.forward.normalize();
  cam.up = (cam.up - cam.up.dot(cam.forward) * cam.forward).normalized();
  cam.width_px *= ss;
  cam.height_px *= ss;
  cam.px_per_m *= ss;
  const Eigen::Vector3d right = cam.right();
  const Eigen::Vector3d d = cam.forward;
  const int W = cam.width_px, H = cam.height_px;
  auto ray_origin = [&](int col, int row) -> Eigen::Vector3d {
    return cam.target_m + ((col + 0.5) - W / 2.0) / cam.px_per_m * right +
           (H / 2.0 - (row + 0.5)) / cam.px_per_m * cam.up - kRayStart_m * d;
  };

  cv::Mat image(H, W, CV_8UC3);
  for (int r = 0; r < H; ++r) {
    const double a = H > 1 ? static_cast<double>(r) / (H - 1) : 0.0;
    const cv::Vec3d c =
        to_vec(style.background_top) * (1.0 - a) + to_vec(style.background_bottom) * a;
    image.row(r).setTo(cv::Scalar(c[0], c[1], c[2]));
  }
  cv::Mat depth(H, W, CV_64F, cv::Scalar(kInf));

  // The floor: a strip around the target, as deep as it is wide on screen, so the grid shows
  // without the floor filling an orthographic image to its top.
  if (style.floor && d.z() < -1e-9) {
    Eigen::Vector3d depth_axis(d.x(), d.y(), 0.0);
    const double half_depth_m = 0.5;
    if (depth_axis.norm() > 1e-9) depth_axis.normalize();
    // At least a pixel wide, or a line falls between pixel centres and vanishes.
    const double half_line = std::max(style.grid_line_width_m / 2.0, 0.5 / cam.px_per_m);
    const double step = style.grid_step_m > 0.0 ? style.grid_step_m : 0.1;
    for (int r = 0; r < H; ++r) {
      for (int c = 0; c < W; ++c) {
        const Eigen::Vector3d o = ray_origin(c, r);
        const double t = (style.floor_z_m - o.z()) / d.z();
        const Eigen::Vector3d p = o + t * d;
        if (std::abs((p - cam.target_m).dot(depth_axis)) > half_depth_m) continue;
        cv::Scalar color = style.floor_color;
        for (double coordinate : {p.x(), p.y()}) {
          const double k = std::round(coordinate / step);
          if (std::abs(coordinate - k * step) <= half_line) {
            const bool major =
                style.major_every > 0 && static_cast<long>(k) % style.major_every == 0;
            color = major ? style.major_grid_color : style.grid_color;
            if (major) break;
          }
        }
        image.at<cv::Vec3b>(r, c) =
            cv::Vec3b(cv::saturate_cast<uchar>(color[0]), cv::saturate_cast<uchar>(color[1]),
                      cv::saturate_cast<uchar>(color[2]));
        depth.at<double>(r, c) = t;
      }
    }
  }

  const Eigen::Vector3d light = style.light_dir.normalized();
  for (const Shape& s : shapes) {
    // Screen rectangle of the shape's bounding box.
    const Eigen::Vector3d half = local_half_extent(s);
    double c0 = kInf, c1 = -kInf, r0 = kInf, r1 = -kInf;
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d local((corner & 1 ? 1 : -1) * half.x(),
                                  (corner & 2 ? 1 : -1) * half.y(),
                                  (corner & 4 ? 1 : -1) * half.z());
      const cv::Point2d p = cam.project(s.pose * local);
      c0 = std::min(c0, p.x);
      c1 = std::max(c1, p.x);
      r0 = std::min(r0, p.y);
      r1 = std::max(r1, p.y);
    }
    const int col_lo = std::max(0, static_cast<int>(std::floor(c0)) - 1);
    const int col_hi = std::min(W - 1, static_cast<int>(std::ceil(c1)) + 1);
    const int row_lo = std::max(0, static_cast<int>(std::floor(r0)) - 1);
    const int row_hi = std::min(H - 1, static_cast<int>(std::ceil(r1)) + 1);
    if (col_lo > col_hi || row_lo > row_hi) continue;

    const Eigen::Isometry3d inverse = s.pose.inverse();
    const Eigen::Vector3d d_local = inverse.linear() * d;
    const cv::Vec3d base = to_vec(s.color);
    for (int r = row_lo; r <= row_hi; ++r) {
      for (int c = col_lo; c <= col_hi; ++c) {
        const Hit hit = intersect(s, inverse * ray_origin(c, r), d_local);
        if (!(hit.t < depth.at<double>(r, c))) continue;
        depth.at<double>(r, c) = hit.t;
        Eigen::Vector3d n = (s.pose.linear() * hit.normal_local).normalized();
        if (n.dot(d) > 0.0) n = -n;
        const double diffuse = std::max(0.0, -n.dot(light));
        // Darker towards the silhouette, so touching parts of one colour stay apart.
        const double facing = -n.dot(d);
        const double shade =
            (style.ambient + (1.0 - style.ambient) * diffuse) * (0.65 + 0.35 * facing);
        const cv::Vec3d v = base * shade;
        image.at<cv::Vec3b>(r, c) =
            cv::Vec3b(cv::saturate_cast<uchar>(v[0]), cv::saturate_cast<uchar>(v[1]),
                      cv::saturate_cast<uchar>(v[2]));
      }
    }
  }

  if (ss == 1) return image;
  cv::Mat out;
  cv::resize(image, out, cv::Size(camera.width_px, camera.height_px), 0, 0, cv::INTER_AREA);
  return out;
}

}  // namespace gaitcoach::reports::render
