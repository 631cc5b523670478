#pragma once
// The evaluation protocols' names (eval/protocols.h runs them; the report reads their
// results), apart from what runs them so that reading a result needs no LibTorch.
#include <string>

namespace ftquad::eval {

// The protocols, one name each. Their text (--protocol, a result's "protocol") is read and
// written by parse_protocol and protocol_name alone.
enum class Protocol { kSurvival, kReturn, kMulti, kLockModes, kTracking, kLatent };
Protocol parse_protocol(const std::string& text);  // InputError naming the six
const char* protocol_name(Protocol p);             // survival, return, multi, lock_modes, tracking, latent

}  // namespace ftquad::eval
