// Crash consistency: `ftquad train` killed with SIGKILL at random moments (checkpoint
// writing included) resumes every time from its newest complete checkpoint, and `ftquad
// reproduce` killed between and inside stages goes on from where it stood. And a loaded
// machine changes no number.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>

#include "helpers.h"

namespace ftquad {
namespace {

namespace fs = std::filesystem;

// Starts the ftquad binary with `args`, stdout and stderr appended to `log`.
pid_t spawn(const std::vector<std::string>& args, const std::string& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (!freopen(log.c_str(), "a", stdout)) _exit(126);
    dup2(fileno(stdout), STDERR_FILENO);
    std::vector<char*> argv = {const_cast<char*>(FTQUAD_BINARY)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(FTQUAD_BINARY, argv.data());
    _exit(127);
  }
  return pid;
}

// A shell command in its own process group (killed as one with kill(-pid)).
pid_t spawn_command(const std::string& command) {
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    execl("/bin/sh", "sh", "-c", command.c_str(), nullptr);
    _exit(127);
  }
  setpgid(pid, pid);
  return pid;
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

size_t lines_in(const fs::path& p) {
  const std::string s = read(p);
  return static_cast<size_t>(std::count(s.begin(), s.end(), '\n'));
}

bool has_partial_write(const fs::path& run) {
  if (!fs::is_directory(run / "checkpoints")) return false;
  for (const auto& f : fs::directory_iterator(run / "checkpoints"))
    if (f.path().extension() == ".tmp") return true;
  return false;
}

// Iteration of the newest checkpoint (-1: none).
int64_t newest_checkpoint_iteration(const fs::path& run) {
  int64_t newest = -1;
  if (!fs::is_directory(run / "checkpoints")) return newest;
  for (const auto& f : fs::directory_iterator(run / "checkpoints")) {
    const std::string name = f.path().filename().string();
    if (name.rfind("iter_", 0) == 0 && f.path().extension() == ".pt")
      newest = std::max<int64_t>(newest, std::stol(name.substr(5)));
  }
  return newest;
}

TEST(CrashConsistency, TrainKilledTwentyTimesResumesEachTimeAndLosesNothing) {
  const int64_t kFrames = 12000;  // ~94 iterations of 16 envs x 8 steps
  test::ScratchDir dir;
  const fs::path run = dir.path / "run", metrics = run / "metrics.jsonl";
  const std::string log = (dir.path / "log").string();
  const std::vector<std::string> train = {"train",
                                          "--config",
                                          test::source_path("configs/train/failure_jt_cnn.yaml"),
                                          "--run-dir",
                                          run.string(),
                                          "--frames",
                                          std::to_string(kFrames),
                                          "--envs",
                                          "16",
                                          "--threads",
                                          "1",
                                          "--set",
                                          "ppo.steps_per_env=8",
                                          "--set",
                                          "train.checkpoint_every=1",
                                          "--set",
                                          "train.eval.every=0",
                                          "--set",
                                          "train.progress=off"};
  std::mt19937 rng(20261216);
  int64_t last = -1;
  int mid_write = 0;  // kills that left a checkpoint half-written
  for (int k = 0; k < 20; ++k) {
    auto args = train;
    if (newest_checkpoint_iteration(run) >= 0) args.push_back("--resume");
    const size_t before = fs::exists(metrics) ? lines_in(metrics) : 0;
    const pid_t pid = spawn(args, log);
    // Once the run has logged a new iteration, kill it: every other time the moment a
    // checkpoint is being written, else at a random moment of the next ~0.2 s (an iteration
    // and its checkpoint take ~0.1 s here).
    int status = 0;
    bool exited = false;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    auto wait_for = [&](const std::function<bool()>& event) {
      while (!(exited = waitpid(pid, &status, WNOHANG) == pid) && !event()) {
        ASSERT_LT(std::chrono::steady_clock::now(), give_up) << "start " << k << " stalled\n" << read(log);
        std::this_thread::sleep_for(std::chrono::microseconds(500));
      }
    };
    wait_for([&] { return fs::exists(metrics) && lines_in(metrics) > before; });
    if (k % 2 == 0) wait_for([&] { return has_partial_write(run); });
    if (!exited) {
      if (k % 2 == 1)
        std::this_thread::sleep_for(std::chrono::microseconds(std::uniform_int_distribution<int>(0, 200000)(rng)));
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      mid_write += has_partial_write(run);
    }
    ASSERT_TRUE(WIFSIGNALED(status) || (WIFEXITED(status) && WEXITSTATUS(status) == 0)) << "start " << k << " failed:\n"
                                                                                        << read(log);
    const int64_t newest = newest_checkpoint_iteration(run);
    EXPECT_GE(newest, last) << "start " << k << ": the newest checkpoint went backwards";
    last = newest;
  }
  ASSERT_GT(last, 0) << "no kill came after a checkpoint";
  EXPECT_GE(mid_write, 1) << "no kill landed inside a checkpoint's writing";

  const test::CliRun final_run = test::ftquad([&] {
    std::string s;
    for (const auto& a : train) s += "'" + a + "' ";
    return s + "--resume";
  }());
  ASSERT_EQ(final_run.code, 0) << final_run.output;
  // One whole line per iteration, in order, none repeated; nothing half-written left.
  std::ifstream in(metrics);
  int64_t expected = 1;
  nlohmann::json j;
  for (std::string line; std::getline(in, line); ++expected) {
    j = nlohmann::json::parse(line, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << "torn line " << expected << ": " << line;
    ASSERT_EQ(j["iteration"].get<int64_t>(), expected);
  }
  EXPECT_EQ(expected - 1, newest_checkpoint_iteration(run));
  EXPECT_GE(j["frames"].get<int64_t>(), kFrames) << "the last line is the budget's end";
  for (const auto& f : fs::recursive_directory_iterator(run)) EXPECT_NE(f.path().extension(), ".tmp") << f.path();
}

// The stage numbers K of the "[reproduce K/N]" lines in `log`, in order.
std::vector<int> announced_stages(const std::string& log) {
  std::vector<int> k;
  const std::string text = read(log);
  for (size_t at = text.find("[reproduce "); at != std::string::npos; at = text.find("[reproduce ", at + 1))
    k.push_back(std::atoi(text.c_str() + at + 11));
  return k;
}

// The lines of `log` that start with `prefix`, up to their " (" or end.
std::vector<std::string> announced(const std::string& log, const std::string& prefix) {
  std::vector<std::string> lines;
  std::stringstream in(log);
  for (std::string line; std::getline(in, line);) {
    const auto at = line.find("] " + prefix);
    if (at != std::string::npos) lines.push_back(line.substr(at + 2, line.find(" (", at) - at - 2));
  }
  return lines;
}

// The tiny reproduction, killed up to 8 times, then run to its end, run again, and carried
// to a fresh folder: the whole of `reproduce`'s bookkeeping in one run of its stages.
TEST(CrashConsistency, ReproduceKilledBetweenAndInsideStagesGoesOnEndsWholeAndSkipsWhatIsDone) {
  test::ScratchDir dir;
  const fs::path out = dir.path / "rep";
  auto reproduce = [](const fs::path& folder) {
    return std::vector<std::string>{"reproduce", "--scale", "tiny",  "--threads",    "1",
                                    "--seeds",   "1,2",     "--out", folder.string()};
  };
  auto run_to_end = [&](const fs::path& folder) {
    std::string s;
    for (const auto& a : reproduce(folder)) s += "'" + a + "' ";
    return test::ftquad(s);
  };
  std::mt19937 rng(20261217);
  int kills = 0, last_stage = 0;
  std::string logs;  // every run's output, for the stages announced
  for (int k = 0; k < 8; ++k) {
    const std::string log = (dir.path / ("log_" + std::to_string(k))).string();
    const pid_t pid = spawn(reproduce(out), log);
    int status = 0;
    bool exited = false;
    // Wait for the run's second stage line: the first may be the stage the last kill cut.
    while (!(exited = waitpid(pid, &status, WNOHANG) == pid) && announced_stages(log).size() < 2)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    if (exited) {  // it finished
      logs += read(log);
      break;
    }
    // Every other kill as a stage begins (between stages), else a random moment inside it.
    if (k % 2 == 1)
      std::this_thread::sleep_for(std::chrono::milliseconds(std::uniform_int_distribution<int>(0, 3000)(rng)));
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    ++kills;
    logs += read(log);
    const std::vector<int> stages = announced_stages(log);
    // A finished stage is never run again: a run starts at the stage the last one was in, or later.
    EXPECT_GE(stages.front(), last_stage) << read(log);
    last_stage = stages.back();
  }
  EXPECT_GE(kills, 4) << "the reproduction ended before the kills";

  const test::CliRun rest = run_to_end(out);
  ASSERT_EQ(rest.code, 0) << rest.output;
  logs += rest.output;
  for (const char* stage : {"train failure_teacher_half",
                            "train base_ss_tcn ",
                            "evaluate failure_jt_cnn_ramp_iterations_return0.1.survival",
                            "train failure_jt_cnn_ramp_budget_seed2",
                            "train base_jt_cnn_ramp_iterations_seed2",
                            "evaluate base_teacher_seed2.return",
                            "evaluate failure_jt_cnn_ramp_iterations_return0.1_seed2.survival",
                            "evaluate standing_base.return",
                            "gait of base_jt_cnn",
                            "train failure_jt_tcn_ramp_iterations_return0.1_seed2",
                            "train base_teacher_half_seed2",
                            "train base_ss_cnn_half_seed2",
                            "train base_ss_cnn_seed2",
                            "train base_ss_tcn_half_seed2",
                            "evaluate base_jt_cnn_ramp_iterations_return0.1.latent",
                            "evaluate base_teacher_seed2.flat_heights.return",
                            "evaluate failure_jt_cnn_ramp_iterations_return0.1_seed2.true_failure.survival",
                            "train base_teacher_blind_seed2",
                            "train failure_ss_cnn_half_teacher_rollouts_seed2",
                            "train failure_jt_cnn_ramp_iterations_return0.1_regularized_seed2",
                            "evaluate failure_jt_cnn_ramp_iterations_return0.1_from_teacher_seed2.return",
                            "write report"})
    EXPECT_NE(logs.find(stage), std::string::npos) << stage;
  // Each seed's [SS] B/2+B/2 distils the [T] B/2 of its own seed, and its [SS] B+B its [T] B,
  // with either adaptor.
  EXPECT_NE(read(out / "runs" / "base_ss_cnn_half_seed2" / "config.yaml").find("teachers/base_teacher_half_seed2.pt"),
            std::string::npos);
  EXPECT_NE(read(out / "runs" / "base_ss_cnn_seed2" / "config.yaml").find("teachers/base_teacher_seed2.pt"),
            std::string::npos);
  EXPECT_NE(read(out / "runs" / "base_ss_tcn_seed2" / "config.yaml").find("teachers/base_teacher_seed2.pt"),
            std::string::npos);
  const std::string report = read(out / "report.md");
  for (const char* row : {"| BaseEnv |", "| FailureEnv |", "[JT] CNN", "Softlock hip", "| 2 | all |"})
    EXPECT_NE(report.find(row), std::string::npos) << row;               // Table II: two seeds of each [JT] CNN
  for (const char* env : {"| BaseEnv | 1 = ", "| FailureEnv | 1 = "}) {  // Table I's [T] B: two seeds
    const size_t row = report.find(env);
    ASSERT_NE(row, std::string::npos) << env << "\n" << report;
    const std::string cell = report.substr(row, report.find(" |", row + std::strlen(env)) - row);
    EXPECT_NE(cell.find("; 2 seeds, "), std::string::npos) << cell;
  }
  EXPECT_TRUE(fs::exists(out / "results" / "standing_failure.return.json"));
  // The series against B: each seed's [T] and [JT] at B/2, B and 2B on the way to 4B, kept
  // checkpoints of the same run, their results kept out of Table I.
  // The gap study's results: in the study "gap", each saying what it changed of its agent.
  EXPECT_NE(read(out / "runs" / "failure_ss_cnn_half_teacher_rollouts_seed2" / "config.yaml").find("rollouts: teacher"),
            std::string::npos);
  EXPECT_NE(read(out / "runs" / "failure_ss_cnn_half_teacher_rollouts_seed2" / "config.yaml")
                .find("teachers/failure_teacher_half_seed2.pt"),
            std::string::npos);
  // Each closer's run has its key, and [JT] from a trained teacher starts from its seed's [T] B/2.
  for (const auto& [closer, key] :
       {std::pair{"regularized", "regularization: {weight: 0.1,"}, std::pair{"phi_clip", "phi_max_grad_norm: 1"},
        std::pair{"dagger", "dagger_every: 20"}, std::pair{"kl_guard", "kl_stop: 0.05"},
        std::pair{"from_teacher", "teachers/failure_teacher_half_seed2.pt"}})
    EXPECT_NE(read(out / "runs" / ("failure_jt_cnn_ramp_iterations_return0.1_" + std::string(closer) + "_seed2") /
                   "config.yaml")
                  .find(key),
              std::string::npos)
        << closer;
  // Every [JT] run but the closer "regularized" keeps regularized online adaptation off, as
  // the rerun trained them (Table I's and Table II's, [JT] TCN, the series, the closers'
  // control), where the presets have it on since.
  int jt_runs = 0;
  for (const auto& d : fs::directory_iterator(out / "runs")) {
    const std::string agent = d.path().filename().string();
    if (agent.find("_jt_") == std::string::npos || agent.find("_regularized") != std::string::npos) continue;
    ++jt_runs;
    EXPECT_NE(read(d.path() / "config.yaml").find("regularization: {weight: 0,"), std::string::npos) << agent;
  }
  // Per seed: Table I's three CNN recipes and its TCN in either env, the series' run, and
  // the four other closers' (phi_clip, dagger, kl_guard, from_teacher).
  EXPECT_EQ(jt_runs, 2 * (2 * 4 + 1 + 4));
  int on_the_way = 0, gap = 0;
  for (const auto& f : fs::directory_iterator(out / "results")) {
    const auto j = nlohmann::json::parse(read(f.path()));
    const auto& agent = j["agent"];
    const std::string name = f.path().filename().string();
    const bool in_gap = name.find(".latent.") != std::string::npos || name.find("true_failure") != std::string::npos ||
                        name.find("flat_heights") != std::string::npos || name.find("_blind") != std::string::npos ||
                        name.find("teacher_rollouts") != std::string::npos ||
                        name.find("_regularized") != std::string::npos || name.find("_phi_clip") != std::string::npos ||
                        name.find("_dagger") != std::string::npos || name.find("_kl_guard") != std::string::npos ||
                        name.find("_from_teacher") != std::string::npos;
    EXPECT_EQ(j.value("study", "") == "gap", in_gap) << name;
    gap += in_gap;
    EXPECT_EQ(j.value("latent", ""), name.find("true_failure") != std::string::npos ? "true_failure" : "") << name;
    const std::string map = j.value("height_map", "sampled");
    EXPECT_EQ(map, name.find("flat_heights") != std::string::npos ? "flat"
                   : name.find("_blind") != std::string::npos     ? "none"
                                                                  : "sampled")
        << name;
    // Table II's agents have the rerun's recipe, the return criterion; the series keeps
    // the fixed ramp without it.
    if (j["protocol"] == "survival" && !in_gap) {
      EXPECT_GT(agent["jt_return_share"].get<double>(), 0) << f.path();
    }
    if (j.value("study", "") != "budget") continue;
    if (agent["method"] == "jt") {
      EXPECT_EQ(agent["jt_return_share"].get<double>(), 0) << f.path();
    }
    EXPECT_EQ(agent["trained_env"], "failure") << f.path();
    if (agent["trained_frames"].get<int64_t>() < agent["frames"].get<int64_t>()) ++on_the_way;
  }
  EXPECT_EQ(on_the_way, 3 * 2 * 2);  // 3 points, [T] and [JT], 2 seeds
  // Per env and seed the latent study, the flat map and the blind teacher; in FailureEnv the
  // true failure and the teacher-rollout [SS], two protocols each, and the five closers' returns.
  EXPECT_EQ(gap, 2 * 2 * 3 + 2 * 4 + 2 * 5);
  int kept = 0;
  for (const auto& f : fs::directory_iterator(out / "budget")) kept += f.path().extension() == ".pt";
  EXPECT_EQ(kept, 3 * 2 * 2);  // the checkpoints the evaluations on the way read
  EXPECT_NE(report.find("[JT] against [T] as the budget grows"), std::string::npos);
  const std::string html = read(out / "report.html");
  EXPECT_NE(html.find("<h2 id=\"budget_chart\">"), std::string::npos) << "the chart of the ratio against B";
  EXPECT_EQ(html.find("id=\"budget\""), html.rfind("id=\"budget\"")) << "one section per id";
  int results = 0;
  for (const auto& f : fs::recursive_directory_iterator(out)) {
    EXPECT_EQ(f.path().string().find(".tmp"), std::string::npos) << f.path();
    if (f.path().parent_path().filename() == "results") {
      ++results;
      EXPECT_FALSE(nlohmann::json::parse(read(f.path()), nullptr, false).is_discarded()) << f.path();
    }
    if (f.path().filename() == "metrics.jsonl") {  // whole lines, each iteration once, in order
      int64_t previous = -1;
      std::ifstream in(f.path());
      for (std::string line; std::getline(in, line);) {
        const auto j = nlohmann::json::parse(line, nullptr, false);
        ASSERT_FALSE(j.is_discarded()) << f.path() << ": torn line " << line;
        if (previous >= 0) {
          EXPECT_EQ(j["iteration"].get<int64_t>(), previous + 1) << f.path();
        }
        previous = j["iteration"].get<int64_t>();
      }
    }
  }
  EXPECT_GT(results, 10);
  // Each teacher grows its penalty curriculum over its own budget: [T] B as [JT] B does.
  auto penalty_weights = [&](const std::string& agent) {
    std::vector<double> w;
    for (const auto& j : test::json_lines(out / "runs" / agent / "metrics.jsonl"))
      w.push_back(j["penalty_weight"].get<double>());
    return w;
  };
  const std::vector<double> jt = penalty_weights("failure_jt_cnn_ramp_budget"),
                            half = penalty_weights("failure_teacher_half");
  EXPECT_EQ(penalty_weights("failure_teacher"), jt);
  ASSERT_EQ(half.size() * 2, jt.size());
  // Past B/4 [T] B/2's penalties are whole, [JT] B's not yet.
  EXPECT_EQ(half[half.size() / 2], 1.0);
  EXPECT_LT(jt[half.size() / 2], 1.0);
  // SS phase 1 is the teacher's run: the half-budget SS run logs phase 2 only.
  const auto ss = test::json_lines(out / "runs" / "failure_ss_cnn_half" / "metrics.jsonl");
  for (const auto& j : ss) EXPECT_EQ(j["phase"], "adaptation");
  EXPECT_FALSE(ss.empty());

  const test::CliRun second = run_to_end(out);
  ASSERT_EQ(second.code, 0) << second.output;
  EXPECT_EQ(second.output.find("train "), std::string::npos) << second.output;
  EXPECT_NE(second.output.find("write report"), std::string::npos);

  // Everything but the run folders carries the reproduction to a fresh folder: nothing is
  // trained or evaluated again, and the report still has its curves and both ramps.
  const fs::path moved = dir.path / "moved";
  fs::create_directories(moved);
  for (const char* d : {"results", "gait", "curves", "teachers", "students"})
    fs::copy(out / d, moved / d, fs::copy_options::recursive);
  // Stopped inside [T] B: it trains again, its whole budget (checked below).
  for (const char* kept : {"curves/failure_teacher.jsonl", "teachers/failure_teacher.pt"}) fs::remove(moved / kept);
  // Stopped after a student's training, before its evaluations: they load its kept
  // checkpoint, and score what they scored from the run folder.
  for (const char* pending : {"results/base_jt_cnn_ramp_budget_seed2.return.json",
                              "gait/failure_jt_cnn_ramp_iterations_return0.1_RL_calf.svg"})
    fs::remove(moved / pending);
  const test::CliRun third = run_to_end(moved);
  ASSERT_EQ(third.code, 0) << third.output;
  EXPECT_NE(third.output.find("train failure_teacher "), std::string::npos) << third.output;
  EXPECT_EQ(third.output.find("train failure_teacher_half"), std::string::npos) << third.output;
  EXPECT_EQ(third.output.find("train base_jt_cnn_ramp_budget_seed2"), std::string::npos) << third.output;
  EXPECT_EQ(announced(third.output, "evaluate "),
            std::vector<std::string>{"evaluate base_jt_cnn_ramp_budget_seed2.return"})
      << third.output;
  // Curves of the whole budget; their values may differ after the first checkpoint, where
  // the first folder's run may have been resumed (a resume restarts the episodes).
  const auto retrained = test::json_lines(moved / "curves" / "failure_teacher.jsonl"),
             first = test::json_lines(out / "curves" / "failure_teacher.jsonl");
  ASSERT_EQ(retrained.size(), first.size());
  EXPECT_EQ(retrained.front(), first.front());
  EXPECT_EQ(read(moved / "gait" / "failure_jt_cnn_ramp_iterations_return0.1_RL_calf.svg"),
            read(out / "gait" / "failure_jt_cnn_ramp_iterations_return0.1_RL_calf.svg"));
  auto scores = [](const fs::path& file) {  // the JSON but the checkpoint's path
    auto j = nlohmann::json::parse(read(file));
    j["agent"].erase("checkpoint");
    return j;
  };
  const fs::path seed2 = fs::path("results") / "base_jt_cnn_ramp_budget_seed2.return.json";
  EXPECT_EQ(scores(moved / seed2), scores(out / seed2));
  EXPECT_EQ(nlohmann::json::parse(read(moved / seed2))["agent"]["checkpoint"],
            (moved / "students" / "base_jt_cnn_ramp_budget_seed2.pt").string());
  // With neither the run folder nor the kept checkpoint: one message naming what to delete.
  fs::remove(moved / seed2);
  fs::remove(moved / "students" / "base_jt_cnn_ramp_budget_seed2.pt");
  const test::CliRun lost = run_to_end(moved);
  EXPECT_EQ(lost.code, 2) << lost.output;
  EXPECT_NE(lost.output.find("delete " + (moved / "curves" / "base_jt_cnn_ramp_budget_seed2.jsonl").string()),
            std::string::npos)
      << lost.output;
  EXPECT_FALSE(fs::exists(moved / seed2));
  EXPECT_NE(read(moved / "report.html").find("id=\"curves\""), std::string::npos);
  // Table I's [JT] columns of every recipe trained, TCN's too, have a figure in both rows.
  const std::string md = read(moved / "report.md");
  auto rows_with_figure = [&md](const std::string& title) {
    std::stringstream table(md);
    int column = -1, rows = 0;
    for (std::string line; std::getline(table, line);) {
      std::vector<std::string> cells;
      std::stringstream in(line);
      for (std::string cell; std::getline(in, cell, '|');) cells.push_back(cell);
      if (column < 0) {
        for (size_t k = 0; k < cells.size() && column < 0; ++k)
          if (cells[k].rfind(" " + title + " /", 0) == 0) column = static_cast<int>(k);
      } else if (line.find("Env |") != std::string::npos && static_cast<int>(cells.size()) > column) {
        rows += cells[column].find(" = ") != std::string::npos;
      } else if (line.empty()) {
        break;
      }
    }
    return rows;
  };
  for (const char* title :
       {"[JT] CNN B, budget ramp", "[JT] CNN B, fixed ramp", "[JT] CNN B, return criterion", "[JT] TCN B"})
    EXPECT_EQ(rows_with_figure(title), 2) << title << "\n" << md;
}

// Determinism is not timing's hostage: training and evaluation give the same numbers with
// every core busy (stress-ng --cpu 2) as without.
TEST(Load, TrainAndEvalGiveTheSameNumbersOnALoadedMachine) {
  if (std::system("command -v stress-ng > /dev/null") != 0)
    GTEST_SKIP() << "stress-ng missing (scripts/setup.sh installs it)";
  test::ScratchDir dir;
  auto numbers = [&](const std::string& tag) {
    const std::string run = (dir.path / ("run_" + tag)).string(),
                      eval = (dir.path / ("eval_" + tag + ".json")).string();
    const auto trained =
        test::ftquad("train --config " + test::source_path("configs/train/failure_jt_cnn.yaml") + " --run-dir " + run +
                     " --frames 2048 --envs 16 --threads 2 --set ppo.steps_per_env=8 --set train.eval.every=0 --set "
                     "train.progress=off");
    EXPECT_EQ(trained.code, 0) << trained.output;
    const auto evaluated = test::ftquad("eval --checkpoint " + run +
                                        "/policy.pt --failures on --episodes 8 --seconds 4 --threads 2 --json " + eval);
    EXPECT_EQ(evaluated.code, 0) << evaluated.output;
    std::string lines;  // every figure but the times
    for (auto j : test::json_lines(run + "/metrics.jsonl")) {
      for (const char* timing : {"act_s", "collect_s", "env_s", "fps", "update_s", "wall_s"}) j.erase(timing);
      lines += j.dump() + "\n";
    }
    auto e = nlohmann::json::parse(std::ifstream(eval));
    e.erase("checkpoint");
    return lines + e.dump();
  };
  const std::string quiet = numbers("quiet");
  const pid_t stress = spawn_command("stress-ng --cpu 2 --timeout 300s --quiet");
  const std::string loaded = numbers("loaded");
  kill(-stress, SIGKILL);
  waitpid(stress, nullptr, 0);
  EXPECT_EQ(loaded, quiet);
}

}  // namespace
}  // namespace ftquad
