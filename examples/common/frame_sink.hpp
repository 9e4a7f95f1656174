#pragma once
// Where the programs' drawn frames go (rollout --frames/--video, train --video-every, drive --video): RGB pictures,
// top row first, written as PNG files (zlib's deflate) or piped to Debian's ffmpeg for an H.264 video. The MuJoCo
// tasks are drawn by mujoco/offscreen_renderer.hpp, the racing simulator by torcs/film.hpp.

#include <mapg/core/error.hpp>

#include <zlib.h>

#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace mapg::examples {

/// Writes RGB `pixels` (top row first) as an 8-bit PNG (zlib's deflate), atomically enough for frames: mapg::Error
/// naming the path if it cannot.
inline void write_png(const std::filesystem::path& path, const std::vector<unsigned char>& pixels, int width,
                      int height) {
  require(pixels.size() == static_cast<std::size_t>(width) * height * 3, "write_png", "needs width · height · 3 bytes",
          pixels.size());
  std::vector<unsigned char> raw;  // each row: filter type 0, then its bytes
  const std::size_t row = static_cast<std::size_t>(width) * 3;
  raw.reserve((row + 1) * static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y) {
    raw.push_back(0);
    raw.insert(raw.end(), pixels.begin() + static_cast<std::ptrdiff_t>(row * static_cast<std::size_t>(y)),
               pixels.begin() + static_cast<std::ptrdiff_t>(row * static_cast<std::size_t>(y + 1)));
  }
  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::vector<unsigned char> packed(packed_size);
  if (compress(packed.data(), &packed_size, raw.data(), static_cast<uLong>(raw.size())) != Z_OK) {
    fail("write_png", "zlib could not compress ", path.string());
  }
  packed.resize(packed_size);
  std::vector<unsigned char> png{0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  const auto put32 = [&png](std::uint32_t v) {
    for (int shift = 24; shift >= 0; shift -= 8) png.push_back(static_cast<unsigned char>(v >> shift));
  };
  const auto chunk = [&](const char* type, const std::vector<unsigned char>& body) {
    put32(static_cast<std::uint32_t>(body.size()));
    const std::size_t start = png.size();
    png.insert(png.end(), type, type + 4);
    png.insert(png.end(), body.begin(), body.end());
    put32(static_cast<std::uint32_t>(crc32(0, png.data() + start, static_cast<uInt>(png.size() - start))));
  };
  std::vector<unsigned char> header;
  for (const int v : {width, height}) {
    for (int shift = 24; shift >= 0; shift -= 8) header.push_back(static_cast<unsigned char>(v >> shift));
  }
  header.insert(header.end(), {8, 2, 0, 0, 0});  // 8 bits, RGB, deflate, no filter method, no interlace
  chunk("IHDR", header);
  chunk("IDAT", packed);
  chunk("IEND", {});
  std::FILE* file = std::fopen(path.string().c_str(), "wb");
  if (file == nullptr) fail("write_png", "cannot open ", path.string());
  const bool written = std::fwrite(png.data(), 1, png.size(), file) == png.size();
  if (std::fclose(file) != 0 || !written) fail("write_png", "cannot write ", path.string());
}

/// Where drawn frames go: PNG files in a directory (`frames`), an H.264 video through Debian's ffmpeg (`video`), or
/// both. The programs give the video 1/dt frames per second, dt being the env's step, so that it plays in simulated
/// time.
class FrameSink {
public:
  FrameSink(std::filesystem::path frames, std::filesystem::path video, int width, int height, double fps)
      : frames_(std::move(frames)), width_(width), height_(height) {
    if (!frames_.empty()) std::filesystem::create_directories(frames_);
    if (!video.empty()) start_ffmpeg(video, fps);
    video_ = std::move(video);
  }
  FrameSink(const FrameSink&) = delete;
  FrameSink& operator=(const FrameSink&) = delete;
  ~FrameSink() {
    if (pipe_ >= 0) {
      ::close(pipe_);
      int status = 0;
      ::waitpid(ffmpeg_, &status, 0);
    }
  }

  [[nodiscard]] bool empty() const noexcept { return frames_.empty() && video_.empty(); }
  [[nodiscard]] int count() const noexcept { return count_; }

  void add(const std::vector<unsigned char>& pixels) {
    ++count_;
    if (!frames_.empty()) {
      char name[32];
      std::snprintf(name, sizeof name, "frame-%05d.png", count_);
      write_png(frames_ / name, pixels, width_, height_);
    }
    if (pipe_ < 0) return;
    std::size_t done = 0;
    while (done < pixels.size()) {
      const ssize_t n = ::write(pipe_, pixels.data() + done, pixels.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) fail("FrameSink", "ffmpeg stopped taking frames for ", video_.string(), " (see its message)");
      done += static_cast<std::size_t>(n);
    }
  }

  /// Ends the video: mapg::Error if ffmpeg failed (or was not found).
  void finish() {
    if (pipe_ < 0) return;
    ::close(std::exchange(pipe_, -1));
    int status = 0;
    while (::waitpid(ffmpeg_, &status, 0) < 0 && errno == EINTR) {
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
      fail("FrameSink", "ffmpeg was not found on PATH (Debian: apt-get install ffmpeg)");
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      fail("FrameSink", "ffmpeg failed to write ", video_.string());
    }
  }

private:
  void start_ffmpeg(const std::filesystem::path& video, double fps) {
    int ends[2];
    if (::pipe2(ends, O_CLOEXEC) != 0) fail("FrameSink", "pipe failed: ", std::strerror(errno));
    const std::string size = std::to_string(width_) + "x" + std::to_string(height_);
    char rate[32];
    std::snprintf(rate, sizeof rate, "%.6g", fps);
    const std::vector<std::string> args{"ffmpeg", "-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo",
                                        "-pix_fmt", "rgb24", "-s", size, "-r", rate, "-i", "-", "-c:v", "libx264",
                                        "-pix_fmt", "yuv420p", video.string()};
    std::vector<char*> argv;
    for (const auto& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
    argv.push_back(nullptr);
    std::fflush(stdout);
    std::fflush(stderr);
    ffmpeg_ = ::fork();
    if (ffmpeg_ < 0) fail("FrameSink", "fork failed: ", std::strerror(errno));
    if (ffmpeg_ == 0) {
      if (::dup2(ends[0], STDIN_FILENO) < 0) ::_exit(126);
      ::execvp("ffmpeg", argv.data());
      ::_exit(127);
    }
    ::close(ends[0]);
    pipe_ = ends[1];
    std::signal(SIGPIPE, SIG_IGN);  // a failed ffmpeg shows as a write error, not as a killed program
  }

  std::filesystem::path frames_;
  std::filesystem::path video_;
  int width_;
  int height_;
  int count_ = 0;
  int pipe_ = -1;
  pid_t ffmpeg_ = -1;
};

}  // namespace mapg::examples
