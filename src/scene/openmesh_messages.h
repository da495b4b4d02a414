#pragma once
// OpenMesh reports problems (invalid indices, non-manifold "complex edges") on its own error stream and goes
// on. While one of these is alive its messages are collected instead, so callers can turn them into one clear
// error; outside any, they go to std::cerr as OpenMesh's own would.
//
// The stream is redirected once per process: its buffer is replaced by a process-wide sink. Connecting and
// disconnecting targets of OpenMesh's multiplexed stream, as this once did per scope, leaks the disconnected
// target (16 bytes a call, once per mesh load and edge extraction: unbounded over a long optimisation).
#include <mutex>
#include <string>

namespace vg {

class OpenMeshMessages {
 public:
  OpenMeshMessages();
  ~OpenMeshMessages();
  OpenMeshMessages(const OpenMeshMessages&) = delete;
  OpenMeshMessages& operator=(const OpenMeshMessages&) = delete;

  /// The first message so far, or "".
  std::string first() const;

  /// How many times this process has changed OpenMesh's error stream (1 once any scope was opened).
  static int redirections();

 private:
  std::unique_lock<std::mutex> lock_;  // one scope at a time: the messages are the process's
};

}  // namespace vg
