#include "ftquad/eval/protocol_kind.h"

#include <stdexcept>
#include <utility>

#include "ftquad/common/error.h"

namespace ftquad::eval {

namespace {
constexpr std::pair<Protocol, const char*> kProtocolNames[] = {
    {Protocol::kSurvival, "survival"},    {Protocol::kReturn, "return"},     {Protocol::kMulti, "multi"},
    {Protocol::kLockModes, "lock_modes"}, {Protocol::kTracking, "tracking"}, {Protocol::kLatent, "latent"}};
}  // namespace

Protocol parse_protocol(const std::string& text) {
  for (const auto& [p, name] : kProtocolNames)
    if (text == name) return p;
  throw InputError("unknown protocol '" + text + "' (survival, return, multi, lock_modes, tracking, latent)");
}

const char* protocol_name(Protocol p) {
  for (const auto& [q, name] : kProtocolNames)
    if (q == p) return name;
  throw std::logic_error("protocol_name: a Protocol without a name");
}

}  // namespace ftquad::eval
