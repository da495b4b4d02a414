#include "scene/openmesh_messages.h"

#include <OpenMesh/Core/System/omstream.hh>
#include <algorithm>
#include <atomic>
#include <iostream>
#include <streambuf>

namespace vg {

namespace {

// Everything OpenMesh writes to omerr() once installed: collected while a scope is open, passed on to
// std::cerr otherwise.
class Sink : public std::streambuf {
 public:
  void collect(bool on) {
    std::lock_guard<std::mutex> lock(mutex_);
    collecting_ = on;
    text_.clear();
  }
  std::string text() {
    std::lock_guard<std::mutex> lock(mutex_);
    return text_;
  }

 protected:
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    std::lock_guard<std::mutex> lock(mutex_);
    // Capped either way: a reader that complains on every turn of a loop (OpenMesh's PLY reader on a bad
    // header printed "Unsupported entry type" at 75 MB/s) must not fill a disk or the memory.
    if (collecting_) {
      const size_t room = text_.size() < kMaxCollected ? kMaxCollected - text_.size() : 0;
      if (room > 0) text_.append(s, std::min(size_t(n), room));
    } else if (forwarded_ < kMaxForwarded) {
      const std::streamsize k = std::min<std::streamsize>(n, std::streamsize(kMaxForwarded - forwarded_));
      std::cerr.write(s, k);
      forwarded_ += size_t(k);
      if (forwarded_ == kMaxForwarded) std::cerr << "\n[further OpenMesh messages not shown]\n";
    }
    return n;
  }
  int_type overflow(int_type c) override {
    if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
    const char ch = traits_type::to_char_type(c);
    xsputn(&ch, 1);
    return c;
  }

 private:
  static constexpr size_t kMaxCollected = 4096;   // the first message is all anyone reads
  static constexpr size_t kMaxForwarded = 65536;  // per process
  std::mutex mutex_;
  bool collecting_ = false;
  size_t forwarded_ = 0;
  std::string text_;
};

std::atomic<int> redirection_count{0};

Sink& sink() {
  // Never destroyed: OpenMesh's streams are statics of its own library and may outlive any of ours.
  static Sink* const installed = [] {
    Sink* s = new Sink;
    ::omerr().flush();
    ::omerr().rdbuf(s);
    // OpenMesh's log and output streams are forwarded under a cap of their own, never collected (they
    // also carry its readers' informational lines): its PLY reader's can_u_read printed "Unsupported
    // keyword" on omlog without end on a bad format line (3.8M lines in 10 s, found by fuzzing).
    static Sink* const log = new Sink;
    ::omlog().flush();
    ::omlog().rdbuf(log);
    ::omout().flush();
    ::omout().rdbuf(log);
    ++redirection_count;
    return s;
  }();
  return *installed;
}

std::mutex& scope_mutex() {
  static std::mutex m;
  return m;
}

}  // namespace

OpenMeshMessages::OpenMeshMessages() : lock_(scope_mutex()) { sink().collect(true); }

OpenMeshMessages::~OpenMeshMessages() {
  ::omerr().flush();
  sink().collect(false);
}

std::string OpenMeshMessages::first() const {
  ::omerr().flush();
  const std::string m = sink().text();
  return m.substr(0, m.find('\n'));
}

int OpenMeshMessages::redirections() { return redirection_count.load(); }

}  // namespace vg
