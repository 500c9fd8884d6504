// File journal and snapshot (see file_journal_store.h). POSIX calls directly: we need fdatasync,
// rename and a directory fsync, which iostreams cannot express.
#include "daemon/state/file_journal_store.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "core/common/error.h"

namespace pelletcell::state {
namespace {

constexpr const char* kJournalName = "journal.jsonl";
constexpr const char* kSnapshotName = "inventory.json";
constexpr const char* kSnapshotTempName = "inventory.json.tmp";

[[noreturn]] void fail(const std::string& what, const std::string& path) {
  throw FileFormatError(what + " " + path + ": " + std::strerror(errno));
}

std::string read_all(int fd, const std::string& path) {
  std::string text;
  char buffer[65536];
  while (true) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("cannot read", path);
    }
    if (n == 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
  }
  return text;
}

void write_all(int fd, std::string_view bytes, const std::string& path) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("cannot write", path);
    }
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
}

void fsync_dir(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) fail("cannot open directory", dir);
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) fail("cannot fsync directory", dir);
}

}  // namespace

FileJournalStore::FileJournalStore(std::string state_dir) : dir_(std::move(state_dir)) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw FileFormatError("cannot create state directory " + dir_ + ": " + ec.message());
  const std::string path = journal_path();
  const bool existed = std::filesystem::exists(path);
  journal_fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC, 0640);
  if (journal_fd_ < 0) fail("cannot open journal", path);
  try {
    // One writer per state directory: a second daemon on it would interleave journals and count
    // pellets twice. The kernel drops the lock when the holder dies, even by SIGKILL.
    if (::flock(journal_fd_, LOCK_EX | LOCK_NB) != 0) {
      if (errno == EWOULDBLOCK)
        throw FileFormatError("state directory " + dir_ + " is in use: another process holds " + path +
                              " (is a second pelletcelld running on it?)");
      fail("cannot lock", path);
    }
    if (!existed) fsync_dir(dir_);
    const std::string text = read_all(journal_fd_, path);
    cell::ParsedJournal parsed;
    try {
      parsed = cell::parse_journal_text(text);
    } catch (const FileFormatError& e) {
      throw FileFormatError(path + ": " + e.what());
    }
    if (parsed.torn_tail) {
      warnings_.push_back(path + ": ignored a torn last line (" + std::to_string(text.size() - parsed.valid_bytes) +
                          " bytes, a write cut short by a crash)");
      if (::ftruncate(journal_fd_, static_cast<off_t>(parsed.valid_bytes)) != 0) fail("cannot truncate", path);
      if (::fdatasync(journal_fd_) != 0) fail("cannot sync", path);
    }
    records_ = std::move(parsed.records);
  } catch (...) {
    ::close(journal_fd_);
    throw;
  }
}

FileJournalStore::~FileJournalStore() {
  if (journal_fd_ >= 0) ::close(journal_fd_);
}

std::string FileJournalStore::journal_path() const { return dir_ + "/" + kJournalName; }
std::string FileJournalStore::snapshot_path() const { return dir_ + "/" + kSnapshotName; }

void FileJournalStore::append(const cell::JournalRecord& record) {
  const std::string line = cell::to_json_line(record) + "\n";
  write_all(journal_fd_, line, journal_path());  // O_APPEND: one write per record
  if (::fdatasync(journal_fd_) != 0) fail("cannot sync", journal_path());
  records_.push_back(record);
}

std::vector<cell::JournalRecord> FileJournalStore::load_records() { return records_; }

void FileJournalStore::save_snapshot(const cell::InventorySnapshot& snapshot) {
  const std::string temp = dir_ + "/" + kSnapshotTempName;
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0640);
  if (fd < 0) fail("cannot create", temp);
  try {
    write_all(fd, cell::to_json(snapshot) + "\n", temp);
    if (::fsync(fd) != 0) fail("cannot fsync", temp);
  } catch (...) {
    ::close(fd);
    throw;
  }
  if (::close(fd) != 0) fail("cannot close", temp);
  if (::rename(temp.c_str(), snapshot_path().c_str()) != 0) fail("cannot rename over", snapshot_path());
  fsync_dir(dir_);
}

std::optional<cell::InventorySnapshot> FileJournalStore::load_snapshot() {
  const std::string path = snapshot_path();
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return std::nullopt;
    fail("cannot open", path);
  }
  std::string text;
  try {
    text = read_all(fd, path);
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
  try {
    return cell::parse_inventory_snapshot(text);
  } catch (const FileFormatError& e) {
    throw FileFormatError(path + ": " + e.what());
  }
}

}  // namespace pelletcell::state
