#pragma once
// OpenMesh reports problems (invalid indices, non-manifold "complex edges") on its own error stream and goes
// on. While one of these is alive its messages are collected instead, so callers can turn them into one clear
// error.
#include <OpenMesh/Core/System/omstream.hh>
#include <iostream>
#include <mutex>
#include <sstream>
#include <string>

namespace vg {

class OpenMeshMessages {
 public:
  OpenMeshMessages() : lock_(mutex()) {
    omerr().disconnect(std::cerr);
    omerr().connect(messages_);
  }
  ~OpenMeshMessages() {
    omerr().flush();
    omerr().disconnect(messages_);
    omerr().connect(std::cerr);
  }
  /// The first message so far, or "".
  std::string first() {
    omerr().flush();
    std::string m = messages_.str();
    return m.substr(0, m.find('\n'));
  }

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  std::ostringstream messages_;
};

}  // namespace vg
