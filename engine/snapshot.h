#pragma once
// Checking a snapshot file (engine/snapshot.cpp has the layout) without building a World
// from it: `decm info RUN_DIR` looks at a run directory whose preset it may not have.
// Any thread.
#include <string>

namespace decm {

// The payload of the snapshot at path: its magic, version and size checked, and its xxh3
// checksum. Throws std::runtime_error naming the file and what is wrong. World::load
// reads through this too.
std::string read_snapshot_payload(const std::string& path);

}  // namespace decm
