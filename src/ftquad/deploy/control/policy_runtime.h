#pragma once
// The student's graph (policy_graph.h) evaluated in plain C++ on one history: what the
// controller runs each tick. At these sizes each LibTorch operator costs 1-4 us of dispatch
// and the student is about 25 of them (docs/performance.md); here an operation is a loop,
// and every value's buffer is sized once, when the graph is planned.
#include <map>
#include <string>
#include <vector>

#include "ftquad/deploy/control/policy_graph.h"

namespace ftquad::deploy {

struct GraphParam {
  std::vector<int64_t> shape;
  std::vector<float> data;  // row-major
};
using GraphParams = std::map<std::string, GraphParam>;

class PolicyRuntime {
 public:
  // Plans `ops` from the input "history" [history, obs_dim] to "actions" [12]: each value's
  // shape, each parameter's shape against its input; a graph that does not fit (an unknown
  // value or parameter, a shape that differs) throws InputError naming `what` and the operation.
  PolicyRuntime(const std::vector<Op>& ops, const GraphParams& params, int history, int obs_dim,
                const std::string& what);
  // history: [H, obs_dim] floats, oldest first -> 12 raw actions.
  void act(const float* history, float* action);

 private:
  struct Step {
    OpKind kind;
    int out = 0, in0 = 0, in1 = -1;  // values
    int64_t kernel = 0, stride = 1, dilation = 1, pad = 0;
    std::vector<float> weight_t;  // kLinear, kConv: [in, out], so that a row's product runs along out
    std::vector<float> bias;      // kLinear, kConv; kNormalize: the mean
    std::vector<float> scale;     // kNormalize
    std::vector<float> taps;      // kConv: one output step's inputs [C * kernel] (index c * kernel + k)
  };
  struct Value {  // [steps, width], row-major
    int64_t steps = 0, width = 0;
    std::vector<float> data;
  };
  void run(Step& s);

  std::vector<Step> steps_;
  std::vector<Value> values_;  // 0: the history; then one per operation
  int actions_ = 0;            // the value that holds "actions"
};

}  // namespace ftquad::deploy
