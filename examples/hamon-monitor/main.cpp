// hamon-monitor: the workspace of seed 7.2 on an organised table-top PCD
// (an OSD scene by default): supporting plane, its convex hull and the
// object clusters, drawn over the cloud's RGB into a PNG.
//   hamon-monitor                                   # learn33 of ../shared/data/osd-tabletop
//   hamon-monitor --pcd FILE.pcd -o picture.png
#include <CLI/CLI.hpp>
#include <cstdio>
#include <hamon/io/image_file.hpp>
#include <hamon/io/pcl_cloud.hpp>
#include <hamon/io/pictures.hpp>
#include <hamon/monitor/workspace.hpp>
#include <opencv2/imgproc.hpp>

using namespace hamon;

int main(int argc, char** argv) {
  CLI::App app{"hamon-monitor: workspace hull and object clusters of a table-top scene"};
  std::string pcd = std::string(HAMON_DATA_DIR) + "/osd-tabletop/learn33.pcd";
  std::string out = "hamon-monitor.png";
  app.add_option("--pcd", pcd, "organised PCD with x y z rgba fields")->capture_default_str();
  app.add_option("-o,--out", out, "output picture (PNG)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    const auto cloud = io::read_pcd<pcl::PointXYZRGBA>(pcd);
    if (cloud->height < 2) throw InputError(pcd + ": the cloud is not organised (height 1)");
    const int W = int(cloud->width), H = int(cloud->height);
    const auto r = monitor::find_objects(io::xyz_view(*cloud), MaskView{}, monitor::WorkspaceOptions{});
    std::printf("%s: workspace %s, %zu plane points, %zu clusters\n", pcd.c_str(), monitor::to_string(r.status()),
                r.workspace.plane_points.size(), r.clusters.size());
    ColorImage img(W, H);
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const auto& p = (*cloud)(std::size_t(u), std::size_t(v));
        img(u, v) = {p.r, p.g, p.b};
      }
    // plane points tinted blue, clusters in distinct colours
    Mask plane(W, H, 0);
    for (int i : r.workspace.plane_points) plane.pixels()[std::size_t(i)] = 255;
    io::overlay_mask(img.view(), plane, {40, 90, 255}, 0.3f);
    const Rgb8 palette[] = {{255, 60, 60}, {60, 220, 60}, {255, 200, 0}, {220, 60, 220}, {0, 220, 220}, {255, 130, 0}, {150, 100, 255}};
    for (std::size_t c = 0; c < r.clusters.size(); ++c) {
      Mask m(W, H, 0);
      for (int i : r.clusters[c].points) m.pixels()[std::size_t(i)] = 255;
      io::overlay_mask(img.view(), m, palette[c % 7], 0.55f);
      const auto& s = r.clusters[c].shape;
      const Intrinsics K = Intrinsics::kinect_vga();
      const int u = int(K.fx * s.centroid_m.x() / s.centroid_m.z() + K.cx), v = int(K.fy * s.centroid_m.y() / s.centroid_m.z() + K.cy);
      char text[64];
      std::snprintf(text, sizeof text, "#%zu %.0fx%.0fx%.0f cm", c, 100 * s.extent_m.x(), 100 * s.extent_m.y(), 100 * s.extent_m.z());
      io::draw_label(img.view(), text, u - 40, v, palette[c % 7]);
    }
    // the hull, projected with the Kinect's intrinsics
    cv::Mat m = io::mat_of(img.view());
    const Intrinsics K = Intrinsics::kinect_vga();
    std::vector<cv::Point> poly;
    for (const auto& h : r.workspace.hull_points())
      poly.emplace_back(int(K.fx * h.x() / h.z() + K.cx), int(K.fy * h.y() / h.z() + K.cy));
    if (!poly.empty()) cv::polylines(m, poly, true, cv::Scalar(255, 255, 0), 2, cv::LINE_AA);
    io::draw_label(img.view(), "workspace hull (yellow), plane (blue), clusters", 10, 20);
    io::write_image(out, img);
    std::printf("wrote %s\n", out.c_str());
  } catch (const Error& e) {
    std::fprintf(stderr, "hamon-monitor: %s\n", e.what());
    return 1;
  }
  return 0;
}
