#pragma once
/// \file
/// OpenNI2 frame source (component hamon::openni2): a live device by URI (or
/// the first one) or an `.oni` recording. Gives depth in millimetres, colour
/// registered to depth when the device has a colour stream, and intrinsics
/// from the device's field of view.
#include <OpenNI.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "hamon/core/error.hpp"
#include "hamon/core/frame.hpp"

namespace hamon::io {

struct OpenNI2Options {
  bool color = true;          ///< open the colour stream too, when the device has one
  int timeout_ms = 2000;      ///< a wait longer than this reports FrameStatus::timeout
  bool register_depth = true; ///< ask the device to register depth to colour
};

class OpenNI2Source {
 public:
  /// Opens `uri`: a device URI, an `.oni` file, or empty for the first device.
  /// Throws FileError for a missing recording and DeviceError when OpenNI2
  /// cannot initialise, finds no device or cannot start the depth stream.
  explicit OpenNI2Source(const std::string& uri = {}, OpenNI2Options opt = {}) : opt_(opt) {
    const bool is_file = uri.size() > 4 && std::filesystem::path(uri).extension() == ".oni";
    if (is_file && !std::filesystem::exists(uri)) throw FileError(uri, "no such OpenNI2 recording");
    check(openni::OpenNI::initialize(), "cannot initialise OpenNI2");
    initialised_ = true;
    if (uri.empty()) {
      openni::Array<openni::DeviceInfo> devices;
      openni::OpenNI::enumerateDevices(&devices);
      if (devices.getSize() == 0) {
        shutdown();
        throw DeviceError("OpenNI2: no depth camera is connected (and no .oni file was given)");
      }
    }
    if (device_.open(uri.empty() ? openni::ANY_DEVICE : uri.c_str()) != openni::STATUS_OK) {
      const std::string msg = openni::OpenNI::getExtendedError();
      shutdown();
      if (is_file) throw FileError(uri, "not a readable OpenNI2 recording: " + msg);
      throw DeviceError("OpenNI2: cannot open device '" + (uri.empty() ? std::string("any") : uri) + "': " + msg);
    }
    uri_ = uri.empty() ? std::string(device_.getDeviceInfo().getUri()) : uri;
    if (auto* pb = device_.getPlaybackControl()) {
      pb->setRepeatEnabled(false);
      pb->setSpeed(-1.0f);  // as fast as the reader asks
    }
    if (device_.hasSensor(openni::SENSOR_DEPTH)) {
      check_or_close(depth_.create(device_, openni::SENSOR_DEPTH), "cannot create the depth stream");
    } else {
      close();
      throw DeviceError("OpenNI2: '" + uri_ + "' has no depth sensor");
    }
    if (opt_.color && device_.hasSensor(openni::SENSOR_COLOR) &&
        color_.create(device_, openni::SENSOR_COLOR) == openni::STATUS_OK) {
      has_color_ = true;
      if (opt_.register_depth &&
          device_.isImageRegistrationModeSupported(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR))
        device_.setImageRegistrationMode(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR);
    }
    check_or_close(depth_.start(), "cannot start the depth stream");
    if (has_color_ && color_.start() != openni::STATUS_OK) has_color_ = false;
  }
  OpenNI2Source(const OpenNI2Source&) = delete;
  OpenNI2Source& operator=(const OpenNI2Source&) = delete;
  ~OpenNI2Source() { close(); }

  [[nodiscard]] const std::string& uri() const noexcept { return uri_; }
  [[nodiscard]] bool has_color() const noexcept { return has_color_; }

  /// Reads the next frame into `out`. Returns end_of_stream at the end of a
  /// recording, timeout when the device sends nothing, bad_frame for a frame
  /// in an unsupported pixel format.
  FrameStatus next(Frame& out) {
    openni::VideoStream* streams[] = {&depth_};
    int ready = -1;
    if (openni::OpenNI::waitForAnyStream(streams, 1, &ready, opt_.timeout_ms) != openni::STATUS_OK)
      return device_.isFile() ? FrameStatus::end_of_stream : FrameStatus::timeout;
    openni::VideoFrameRef df;
    if (depth_.readFrame(&df) != openni::STATUS_OK || !df.isValid()) return FrameStatus::bad_frame;
    if (device_.isFile() && df.getFrameIndex() <= last_index_) return FrameStatus::end_of_stream;
    last_index_ = df.getFrameIndex();
    const auto fmt = df.getVideoMode().getPixelFormat();
    if (fmt != openni::PIXEL_FORMAT_DEPTH_1_MM && fmt != openni::PIXEL_FORMAT_DEPTH_100_UM)
      return FrameStatus::bad_frame;
    const int w = df.getWidth(), h = df.getHeight();
    out.depth_mm = DepthImageMm(w, h);
    const auto* src = static_cast<const std::uint8_t*>(df.getData());
    for (int v = 0; v < h; ++v) {
      const auto* row = reinterpret_cast<const std::uint16_t*>(src + std::size_t(v) * df.getStrideInBytes());
      for (int u = 0; u < w; ++u)
        out.depth_mm(u, v) = fmt == openni::PIXEL_FORMAT_DEPTH_1_MM ? row[u] : std::uint16_t(row[u] / 10);
    }
    const double hfov = depth_.getHorizontalFieldOfView(), vfov = depth_.getVerticalFieldOfView();
    out.intrinsics = {w / (2.0 * std::tan(hfov / 2)), h / (2.0 * std::tan(vfov / 2)), (w - 1) / 2.0, (h - 1) / 2.0, w, h};
    out.timestamp_s = double(df.getTimestamp()) * 1e-6;
    out.index = df.getFrameIndex();
    out.origin = uri_;
    out.color.reset();
    if (has_color_) {
      openni::VideoFrameRef cf;
      if (color_.readFrame(&cf) == openni::STATUS_OK && cf.isValid() &&
          cf.getVideoMode().getPixelFormat() == openni::PIXEL_FORMAT_RGB888 && cf.getWidth() == w &&
          cf.getHeight() == h) {
        ColorImage c(w, h);
        const auto* cs = static_cast<const std::uint8_t*>(cf.getData());
        for (int v = 0; v < h; ++v)
          std::memcpy(c.data() + std::size_t(v) * w, cs + std::size_t(v) * cf.getStrideInBytes(), std::size_t(w) * 3);
        out.color = std::move(c);
      }
    }
    return FrameStatus::ok;
  }

 private:
  static void check(openni::Status s, const char* what) {
    if (s != openni::STATUS_OK) throw DeviceError(std::string("OpenNI2: ") + what + ": " + openni::OpenNI::getExtendedError());
  }
  void check_or_close(openni::Status s, const char* what) {
    if (s != openni::STATUS_OK) {
      const std::string msg = openni::OpenNI::getExtendedError();
      close();
      throw DeviceError("OpenNI2: " + std::string(what) + " on '" + uri_ + "': " + msg);
    }
  }
  void close() {
    if (depth_.isValid()) {
      depth_.stop();
      depth_.destroy();
    }
    if (color_.isValid()) {
      color_.stop();
      color_.destroy();
    }
    if (device_.isValid()) device_.close();
    shutdown();
  }
  void shutdown() {
    if (initialised_) openni::OpenNI::shutdown();
    initialised_ = false;
  }

  OpenNI2Options opt_;
  openni::Device device_;
  openni::VideoStream depth_, color_;
  bool initialised_ = false, has_color_ = false;
  std::string uri_;
  int last_index_ = -1;
};

}  // namespace hamon::io
