#pragma once
// An mp4 written by ffmpeg from raw RGB frames through a pipe; the file appears (renamed from
// a temporary one) only when finish() succeeds.
#include <cstdio>
#include <string>
#include <vector>

namespace ftquad::viewer {

class VideoWriter {
 public:
  // InputError when ffmpeg cannot be started.
  VideoWriter(const std::string& path, int width, int height, double fps);
  ~VideoWriter();  // without finish(): no file
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // width x height x 3 bytes, bottom row first (flipped by ffmpeg).
  void write(const std::vector<unsigned char>& rgb);
  void finish();
  long frames() const { return frames_; }

 private:
  std::string path_, tmp_;
  FILE* pipe_ = nullptr;
  long frames_ = 0;
};

}  // namespace ftquad::viewer
