// SPDX-License-Identifier: AGPL-3.0-or-later
#include "core/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/interrupt.h"

namespace probebake {
namespace {

Status ioError(const std::string& path, const std::string& what) {
  return {ErrorCode::kIo, path + ": " + what + ": " + std::strerror(errno)};
}

}  // namespace

std::string temporaryPathFor(const std::string& target) {
  const std::filesystem::path p(target);
  return (p.parent_path() / ("." + p.filename().string() + ".tmp-" + std::to_string(getpid())))
      .string();
}

// Temporaries of `target` left by runs that were killed (kill -9 cannot be cleaned up after):
// `.NAME.tmp-PID` whose process no longer exists.
void removeStaleTemporaries(const std::string& target) {
  const std::filesystem::path t(target);
  const std::string prefix = "." + t.filename().string() + ".tmp-";
  std::filesystem::path dir = t.parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.empty() || digits.size() > 9 ||
        digits.find_first_not_of("0123456789") != std::string::npos)
      continue;
    const pid_t pid = pid_t(std::stol(digits));
    if (pid != getpid() && kill(pid, 0) != 0 && errno == ESRCH) unlink(entry.path().c_str());
  }
}

Status claimTemporary(const std::string& temporary, const std::string& target) {
  removeStaleTemporaries(target);
  unlink(temporary.c_str());
  const int fd = open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) return ioError(target, "cannot write");
  close(fd);
  return Status::ok();
}

Status writeTemporaryFrom(const std::string& temporary, const std::string& target,
                          const std::function<bool(const ByteSink&)>& produce) {
  const int fd = open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) return ioError(target, "cannot write");
  Status failed = Status::ok();
  const ByteSink put = [&](const uint8_t* data, size_t size) {
    if (interrupted()) {  // a large file stops at the next piece, not at its end
      failed = checkInterrupted(target + " not written");
      return false;
    }
    size_t done = 0;
    while (done < size) {
      const ssize_t n = write(fd, data + done, size - done);
      if (n < 0) {
        if (errno == EINTR) continue;
        failed = ioError(target, "write failed");
        return false;
      }
      done += size_t(n);
    }
    return true;
  };
  const bool produced = produce(put);
  if (failed.isOk() && !produced) failed = {ErrorCode::kInternal, target + ": encoding failed"};
  if (!failed.isOk()) {
    close(fd);
    unlink(temporary.c_str());
    return failed;
  }
  if (fsync(fd) != 0 || close(fd) != 0) {
    const Status s = ioError(target, "cannot flush to disk");
    unlink(temporary.c_str());
    return s;
  }
  return Status::ok();
}

Status writeTemporary(const std::string& temporary, const std::string& target,
                      const std::vector<uint8_t>& bytes) {
  return writeTemporaryFrom(temporary, target,
                            [&](const ByteSink& put) { return put(bytes.data(), bytes.size()); });
}

Status syncFile(const std::string& path) {
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return ioError(path, "cannot reopen");
  const bool ok = fsync(fd) == 0;
  close(fd);
  return ok ? Status::ok() : ioError(path, "cannot flush to disk");
}

Status commitFile(const std::string& temporary, const std::string& target) {
  if (std::rename(temporary.c_str(), target.c_str()) != 0) {
    const Status s = ioError(target, "cannot replace");
    unlink(temporary.c_str());
    return s;
  }
  std::string dir = std::filesystem::path(target).parent_path().string();
  if (dir.empty()) dir = ".";
  const int fd = open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    fsync(fd);
    close(fd);
  }
  return Status::ok();
}

Status readFile(const std::string& path, std::vector<uint8_t>* bytes, size_t head_size,
                const HeadCheck& check_head) {
  bytes->clear();
  // Non-blocking open: opening a FIFO for reading would otherwise wait for a writer forever.
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) return ioError(path, "cannot open");
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    close(fd);
    return {ErrorCode::kIo, path + ": not a regular file"};
  }
  fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  const size_t size = size_t(st.st_size);
  size_t done = 0;
  auto readUpTo = [&](size_t end) -> Status {
    while (done < end) {
      const ssize_t got = read(fd, bytes->data() + done, end - done);
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) return ioError(path, "read failed");
      done += size_t(got);
    }
    return Status::ok();
  };
  if (check_head) {
    const size_t head = std::min(size, head_size);
    bytes->resize(head);
    Status s = readUpTo(head);
    if (s.isOk()) {
      const std::string error = check_head(bytes->data(), head, size);
      if (!error.empty()) s = {ErrorCode::kBadInput, path + ": " + error};
    }
    if (!s.isOk()) {
      close(fd);
      bytes->clear();
      return s;
    }
  }
  bytes->resize(size);
  const Status s = readUpTo(size);
  close(fd);
  if (!s.isOk()) bytes->clear();
  return s;
}

Status writeAtomically(const std::string& target,
                       const std::function<Status(const std::string& temporary)>& write) {
  const std::string tmp = temporaryPathFor(target);
  PB_RETURN_IF_ERROR(claimTemporary(tmp, target));
  Status s = write(tmp);
  if (s.isOk()) s = checkInterrupted(target + " not written");
  if (s.isOk()) s = commitFile(tmp, target);
  if (!s.isOk()) std::remove(tmp.c_str());
  return s;
}

Status writeToStdout(const void* data, size_t size) {
  if (std::fwrite(data, 1, size, stdout) != size || std::fflush(stdout) != 0)
    return {ErrorCode::kIo, "stdout: write failed"};
  return Status::ok();
}

Status writeFileAtomically(const std::string& target, const std::string& text) {
  return writeAtomically(target, [&](const std::string& tmp) {
    return writeTemporary(tmp, target, std::vector<uint8_t>(text.begin(), text.end()));
  });
}


Status checkOutputFile(const std::string& path, const std::string& debug_dir) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    return {ErrorCode::kUsage,
            path + ": an output would replace something that is not a regular file"};
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (parent.empty() || (!debug_dir.empty() && (parent / "").lexically_normal() ==
                                                   (std::filesystem::path(debug_dir) / "").lexically_normal()))
    return Status::ok();
  std::error_code ec;
  if (!std::filesystem::is_directory(parent, ec))
    return {ErrorCode::kIo,
            path + ": cannot write: the folder " + parent.string() + " does not exist"};
  return Status::ok();
}

namespace {

// Two paths name the same file (existing ones by inode, others by their normal form).
bool sameFile(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (std::filesystem::equivalent(a, b, ec)) return true;
  return std::filesystem::weakly_canonical(a, ec) == std::filesystem::weakly_canonical(b, ec) && !ec;
}

}  // namespace

Status checkOutputFiles(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs,
                        const std::string& made_dir) {
  for (size_t i = 0; i < outputs.size(); ++i) {
    const std::string& out = outputs[i];
    if (out.empty() || out == kStdout) continue;  // stdout is written last, after every file
    PB_RETURN_IF_ERROR(checkOutputFile(out, made_dir));
    for (const std::string& in : inputs)
      if (!in.empty() && sameFile(out, in))
        return {ErrorCode::kUsage, out + ": an output would overwrite the input " + in};
    for (size_t j = 0; j < i; ++j)
      if (!outputs[j].empty() && outputs[j] != kStdout && sameFile(out, outputs[j]))
        return {ErrorCode::kUsage, out + ": named for two outputs"};
  }
  return Status::ok();
}

}  // namespace probebake
