#pragma once
// Per-iteration training metrics: one JSON object per line in metrics.jsonl, and the same
// scalars in a TensorBoard event file (events.out.tfevents.*) so runs can be watched live.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <fstream>
#include <string>

namespace ftquad::rl {

// Writes TensorBoard's event format: TFRecords (length, masked CRC-32C, payload, masked
// CRC-32C) holding Event protobufs with scalar summaries, encoded by hand.
class TensorBoardWriter {
 public:
  explicit TensorBoardWriter(const std::string& dir);
  void scalar(const std::string& tag, double value, int64_t step, double wall_time);
  void flush() { out_.flush(); }
  const std::string& path() const { return path_; }

 private:
  void record(const std::string& payload);
  std::string path_;
  std::ofstream out_;
};

uint32_t crc32c(const char* data, size_t n);

class MetricsLog {
 public:
  // Opens run_dir/metrics.jsonl; with `keep_through` >= 0 keeps the lines of iterations up
  // to it (a resume) and drops later ones, which the resumed run repeats.
  MetricsLog(const std::string& run_dir, int64_t keep_through);
  // Appends the line and logs every number in it (nested objects as "a/b") to TensorBoard.
  void write(const nlohmann::json& line);

 private:
  std::ofstream jsonl_;
  TensorBoardWriter tb_;
};

}  // namespace ftquad::rl
