#pragma once
// A TCP port for a rendezvous on this machine (data-parallel ranks' store, tests' servers).

namespace ftquad {

// A port of 127.0.0.1 that no one listens on now (a store binds it moments later).
int free_local_port();

}  // namespace ftquad
