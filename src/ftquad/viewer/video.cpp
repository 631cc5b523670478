#include "ftquad/viewer/video.h"

#include <sys/wait.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>

#include "ftquad/common/error.h"

namespace ftquad::viewer {

VideoWriter::VideoWriter(const std::string& path, int width, int height, double fps)
    : path_(path), tmp_(path + ".tmp.mp4") {
  if (std::system("command -v ffmpeg > /dev/null 2>&1") != 0)
    throw InputError("--video needs ffmpeg (apt-get install ffmpeg)");
  const std::string cmd = "ffmpeg -loglevel error -y -f rawvideo -pix_fmt rgb24 -s " + std::to_string(width) + "x" +
                          std::to_string(height) + " -r " + std::to_string(fps) +
                          " -i - -vf vflip -pix_fmt yuv420p -c:v libx264 '" + tmp_ + "'";
  std::signal(SIGPIPE, SIG_IGN);  // an ffmpeg that quits shows up as a failed write, not a killed process
  pipe_ = popen(cmd.c_str(), "w");
  if (!pipe_) throw InputError("cannot start ffmpeg for '" + path + "'");
}

VideoWriter::~VideoWriter() {
  if (pipe_) {
    pclose(pipe_);
    std::filesystem::remove(tmp_);
  }
}

void VideoWriter::write(const std::vector<unsigned char>& rgb) {
  if (std::fwrite(rgb.data(), 1, rgb.size(), pipe_) != rgb.size())
    throw InputError("ffmpeg stopped taking frames for '" + path_ + "'");
  ++frames_;
}

void VideoWriter::finish() {
  const int status = pclose(pipe_);
  pipe_ = nullptr;
  std::error_code ec;
  if (status != 0 || frames_ == 0) {
    std::filesystem::remove(tmp_, ec);
    throw InputError("ffmpeg could not write '" + path_ + "'");
  }
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) throw InputError("cannot write '" + path_ + "': " + ec.message());
}

}  // namespace ftquad::viewer
