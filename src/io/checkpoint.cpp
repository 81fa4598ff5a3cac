// A run's checkpoint (include/qdgrasp/io/checkpoint.hpp): the binary journal of evaluation
// results, frame by frame.
#include "qdgrasp/io/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <algorithm>
#include <chrono>
#include <cstring>
#include <type_traits>

#include "qdgrasp/common/error.hpp"

namespace qdgrasp::io {

namespace {

constexpr char kMagic[8] = {'Q', 'D', 'G', 'R', 'A', 'S', 'P', 'C'};
constexpr std::uint32_t kVersion = 2;  // 2: the run key leaves out the budget (run --resume --budget)
constexpr std::uint32_t kByteOrder = 0x01020304;
constexpr std::uint32_t kFrameMagic = 0x314d5246;  // "FRM1"
constexpr std::size_t kHeaderBytes = sizeof kMagic + 2 * sizeof(std::uint32_t) + sizeof(std::uint64_t);
// A frame larger than this is taken for corruption (a generation's records are a few MB).
constexpr std::uint64_t kMaxFrameBytes = std::uint64_t(1) << 34;

std::uint64_t fnv1a(const char* data, std::size_t n, std::uint64_t h = 1469598103934665603ull) {
  for (std::size_t i = 0; i < n; ++i) h = (h ^ std::uint8_t(data[i])) * 1099511628211ull;
  return h;
}

std::uint64_t genome_hash(const Eigen::VectorXd& g) {
  return fnv1a(reinterpret_cast<const char*>(g.data()), std::size_t(g.size()) * sizeof(double));
}

// Encoding: fixed-size values by their bytes, sequences and strings with a u64 length.
struct Encoder {
  std::string& out;
  template <typename T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void put_string(const std::string& s) {
    put(std::uint64_t(s.size()));
    out.append(s);
  }
  void put_vector(const Eigen::VectorXd& v) {
    put(std::uint64_t(v.size()));
    out.append(reinterpret_cast<const char*>(v.data()), std::size_t(v.size()) * sizeof(double));
  }
  void put_doubles(const std::vector<double>& v) {
    put(std::uint64_t(v.size()));
    out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
  }
  void put_displacement(const eval::Displacement& d) {
    put(d.translation);
    put(d.rotation);
  }
  void put_result(const eval::EvaluationResult& r) {
    put(std::uint8_t(r.status));
    put(std::uint8_t(r.is_valid));
    put(std::uint8_t(r.touched));
    put(std::uint8_t(r.success));
    put(std::int32_t(r.fitness));
    put(std::uint64_t(r.shakes.size()));
    for (const auto& s : r.shakes) {
      put_string(s.name);
      put(std::uint8_t(s.survived));
      put(std::int32_t(s.targets_done));
      put(std::int32_t(s.steps));
      put_doubles(s.joint_after_target);
      put(s.joint_peak);
      put_displacement(s.object_in_hand);
    }
    for (int i = 0; i < 3; ++i) put(r.descriptor[i]);
    const Eigen::Matrix4d m = r.base_pose.matrix();
    for (int i = 0; i < 16; ++i) put(m.data()[i]);
    put(std::int32_t(r.synergy));
    put_vector(r.joints_before);
    put_vector(r.joints_after);
    put_displacement(r.object_during_closing);
    put(std::int32_t(r.steps));
    put(std::int32_t(r.dr_score));
    put(std::int32_t(r.dr_trials));
    put(std::int32_t(r.dr_steps));
    put_string(r.message);
    const auto& t = r.time;
    for (const double v : {t.precheck, t.setup, t.closing, t.shaking, t.stepping, t.domain_randomisation, t.total}) put(v);
    put(std::uint64_t(r.cross_checks.size()));
    for (const auto& c : r.cross_checks) {
      put_string(c.engine);
      put(std::uint8_t(c.status));
      put(std::uint8_t(c.success));
      put(std::int32_t(c.fitness));
    }
  }
};

struct Decoder {
  const std::string& in;
  std::size_t at = 0;
  const std::filesystem::path& file;
  void need(std::size_t n) const {
    QDGRASP_THROW_UNLESS(n <= in.size() - at, file.string(), ": checkpoint frame ends inside a record (",
                         in.size(), " bytes): corrupt");
  }
  template <typename T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, in.data() + at, sizeof v);
    at += sizeof v;
    return v;
  }
  std::uint64_t get_length(std::size_t item_bytes) {
    const auto n = get<std::uint64_t>();
    QDGRASP_THROW_UNLESS(item_bytes == 0 || n <= (in.size() - at) / item_bytes, file.string(),
                         ": checkpoint record with a length of ", n, " past its frame: corrupt");
    return n;
  }
  std::string get_string() {
    const auto n = get_length(1);
    std::string s = in.substr(at, n);
    at += n;
    return s;
  }
  Eigen::VectorXd get_vector() {
    const auto n = get_length(sizeof(double));
    Eigen::VectorXd v(static_cast<Eigen::Index>(n));
    if (n > 0) std::memcpy(v.data(), in.data() + at, n * sizeof(double));
    at += n * sizeof(double);
    return v;
  }
  std::vector<double> get_doubles() {
    const auto n = get_length(sizeof(double));
    std::vector<double> v(n);
    if (n > 0) std::memcpy(v.data(), in.data() + at, n * sizeof(double));
    at += n * sizeof(double);
    return v;
  }
  eval::Displacement get_displacement() {
    eval::Displacement d;
    d.translation = get<double>();
    d.rotation = get<double>();
    return d;
  }
  eval::Status get_status() {
    const auto s = get<std::uint8_t>();
    QDGRASP_THROW_UNLESS(s <= std::uint8_t(eval::Status::PhysicsFailure), file.string(), ": checkpoint status ",
                         int(s), " unknown: corrupt");
    return eval::Status(s);
  }
  eval::EvaluationResult get_result() {
    eval::EvaluationResult r;
    r.status = get_status();
    r.is_valid = get<std::uint8_t>() != 0;
    r.touched = get<std::uint8_t>() != 0;
    r.success = get<std::uint8_t>() != 0;
    r.fitness = get<std::int32_t>();
    r.shakes.resize(get_length(1));
    for (auto& s : r.shakes) {
      s.name = get_string();
      s.survived = get<std::uint8_t>() != 0;
      s.targets_done = get<std::int32_t>();
      s.steps = get<std::int32_t>();
      s.joint_after_target = get_doubles();
      s.joint_peak = get<double>();
      s.object_in_hand = get_displacement();
    }
    for (int i = 0; i < 3; ++i) r.descriptor[i] = get<double>();
    Eigen::Matrix4d m;
    for (int i = 0; i < 16; ++i) m.data()[i] = get<double>();
    r.base_pose.matrix() = m;
    r.synergy = get<std::int32_t>();
    r.joints_before = get_vector();
    r.joints_after = get_vector();
    r.object_during_closing = get_displacement();
    r.steps = get<std::int32_t>();
    r.dr_score = get<std::int32_t>();
    r.dr_trials = get<std::int32_t>();
    r.dr_steps = get<std::int32_t>();
    r.message = get_string();
    auto& t = r.time;
    for (double* v : {&t.precheck, &t.setup, &t.closing, &t.shaking, &t.stepping, &t.domain_randomisation, &t.total}) {
      *v = get<double>();
    }
    r.cross_checks.resize(get_length(1));
    for (auto& c : r.cross_checks) {
      c.engine = get_string();
      c.status = get_status();
      c.success = get<std::uint8_t>() != 0;
      c.fitness = get<std::int32_t>();
    }
    return r;
  }
};

std::string header(std::uint64_t key) {
  std::string h(kMagic, sizeof kMagic);
  Encoder e{h};
  e.put(kVersion);
  e.put(kByteOrder);
  e.put(key);
  return h;
}

/// Reads one frame's payload at the stream's position; false at the end or at a torn or corrupt
/// frame (what a kill mid-write leaves).
bool read_frame(std::ifstream& in, std::string& payload) {
  std::uint32_t magic = 0;
  std::uint64_t size = 0, checksum = 0;
  if (!in.read(reinterpret_cast<char*>(&magic), sizeof magic) || magic != kFrameMagic) return false;
  if (!in.read(reinterpret_cast<char*>(&size), sizeof size) || size > kMaxFrameBytes) return false;
  payload.resize(size);
  if (!in.read(payload.data(), std::streamsize(size))) return false;
  if (!in.read(reinterpret_cast<char*>(&checksum), sizeof checksum)) return false;
  return checksum == fnv1a(payload.data(), payload.size());
}

}  // namespace

std::uint64_t run_key(std::string_view config_text) { return fnv1a(config_text.data(), config_text.size()); }

std::uint64_t run_key_of_recorded_config(std::string_view config_yaml) {
  std::string text;
  text.reserve(config_yaml.size());
  while (!config_yaml.empty()) {
    const std::size_t end = config_yaml.find('\n');
    const std::string_view line = config_yaml.substr(0, end);
    if (line.starts_with("budget:")) text += "budget: 1";
    else if (line.starts_with("threads:")) text += "threads: 0";
    else text += line;
    if (end == std::string_view::npos) break;
    text += '\n';
    config_yaml.remove_prefix(end + 1);
  }
  return run_key(text);
}

CheckpointReader::CheckpointReader(const std::filesystem::path& file, std::uint64_t key, std::uint64_t recorded_key)
    : file_(file) {
  in_.open(file, std::ios::binary);
  QDGRASP_THROW_UNLESS(in_.is_open(), file.string(), ": cannot open the checkpoint");
  std::string h(kHeaderBytes, '\0');
  const bool whole = bool(in_.read(h.data(), std::streamsize(h.size())));
  // A header cut short: the run was killed while creating the file, before any generation; there
  // is nothing to replay (valid_bytes 0: the writer starts the file again).
  if (!whole && std::memcmp(h.data(), kMagic, std::min<std::size_t>(sizeof kMagic, std::size_t(in_.gcount()))) == 0) {
    return;
  }
  QDGRASP_THROW_UNLESS(whole && std::memcmp(h.data(), kMagic, sizeof kMagic) == 0, file.string(),
                       ": not a qdgrasp checkpoint (no QDGRASPC header)");
  std::uint32_t version = 0, order = 0;
  std::uint64_t stored_key = 0;
  std::memcpy(&version, h.data() + 8, 4);
  std::memcpy(&order, h.data() + 12, 4);
  std::memcpy(&stored_key, h.data() + 16, 8);
  QDGRASP_THROW_UNLESS(order == kByteOrder, file.string(), ": checkpoint written on a machine of another byte order");
  QDGRASP_THROW_UNLESS(version == kVersion, file.string(), ": checkpoint format version ", version,
                       ", this qdgrasp reads version ", kVersion, " (written by another qdgrasp: run it again without --resume, "
                       "or resume it with the qdgrasp that wrote it)");
  key_ = stored_key;
  QDGRASP_THROW_UNLESS(stored_key == key || (recorded_key != 0 && stored_key == recorded_key), file.string(),
                       ": checkpoint of another configuration than the run folder's config.yaml (run key ", stored_key,
                       ", config.yaml gives ", key, "): the file was edited, or the folder mixes two runs");
  // One pass over the frames for their times and where the valid part ends; the records are
  // decoded later, frame by frame, as the replay asks for them.
  valid_bytes_ = kHeaderBytes;
  std::string payload;
  while (read_frame(in_, payload)) {
    Decoder d{payload, 0, file_};
    const auto generation = d.get<std::uint64_t>();
    if (generation != times_.size()) break;  // not the next generation: corrupt from here
    GenerationTimes t;
    t.wall = d.get<double>();
    t.evaluation = d.get<double>();
    t.bookkeeping = d.get<double>();
    t.cpu = d.get<double>();
    t.io = d.get<double>();
    evaluations_ += d.get<std::uint64_t>();
    times_.push_back(t);
    valid_bytes_ = std::uint64_t(in_.tellg());
  }
  in_.clear();
  in_.seekg(std::streamoff(kHeaderBytes));
}

bool CheckpointReader::load_next_frame() {
  frame_.clear();
  next_ = 0;
  if (frames_read_ >= times_.size()) return false;
  std::string payload;
  QDGRASP_THROW_UNLESS(read_frame(in_, payload), file_.string(), ": checkpoint frame ", frames_read_,
                       " changed while the run was resuming");
  ++frames_read_;
  Decoder d{payload, 0, file_};
  (void)d.get<std::uint64_t>();  // generation, checked on opening
  for (int i = 0; i < 5; ++i) (void)d.get<double>();
  const auto n = d.get<std::uint64_t>();
  frame_.reserve(std::size_t(std::min<std::uint64_t>(n, payload.size())));
  for (std::uint64_t i = 0; i < n; ++i) {
    Entry e;
    e.id = d.get<std::uint64_t>();
    e.genome_hash = d.get<std::uint64_t>();
    e.result = d.get_result();
    frame_.push_back(std::move(e));
  }
  QDGRASP_THROW_UNLESS(d.at == payload.size(), file_.string(), ": checkpoint frame ", frames_read_ - 1,
                       " has ", payload.size() - d.at, " bytes after its records: corrupt");
  return true;
}

std::optional<eval::EvaluationResult> CheckpointReader::recall(const pipeline::GraspRecord& asked) {
  // Records the search did not ask for (results it reused) are passed over.
  while (true) {
    while (next_ < frame_.size() && frame_[next_].id < asked.id) ++next_;
    if (next_ < frame_.size()) break;
    if (!load_next_frame()) return std::nullopt;
  }
  const Entry& e = frame_[next_];
  QDGRASP_THROW_UNLESS(e.id == asked.id, file_.string(), ": the resumed search asks for evaluation ", asked.id,
                       ", which the checkpointed run did not make (it made ", e.id,
                       " next): the code or the configuration changed; start the run again without --resume");
  QDGRASP_THROW_UNLESS(e.genome_hash == genome_hash(asked.genome), file_.string(), ": evaluation ", asked.id,
                       " asks for another genome than the checkpointed run did: the code or the configuration "
                       "changed; start the run again without --resume");
  ++next_;
  return e.result;
}

CheckpointWriter::CheckpointWriter(const std::filesystem::path& file, std::uint64_t key, std::uint64_t keep_bytes)
    : file_(file) {
  fd_ = ::open(file.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | (keep_bytes == 0 ? O_TRUNC : 0), 0644);
  QDGRASP_THROW_UNLESS(fd_ >= 0, file.string(), ": cannot open the checkpoint for writing: ", std::strerror(errno));
  if (keep_bytes == 0) {
    write_all(header(key));
  } else {
    QDGRASP_THROW_UNLESS(::ftruncate(fd_, off_t(keep_bytes)) == 0 && ::lseek(fd_, off_t(keep_bytes), SEEK_SET) >= 0,
                         file.string(), ": cannot cut the checkpoint at ", keep_bytes, " bytes: ", std::strerror(errno));
  }
  QDGRASP_THROW_UNLESS(::fsync(fd_) == 0, file.string(), ": fsync failed: ", std::strerror(errno));
}

CheckpointWriter::~CheckpointWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void CheckpointWriter::rekey(std::uint64_t key) {
  const std::string h = header(key);
  const std::size_t at = sizeof kMagic + 2 * sizeof(std::uint32_t);
  QDGRASP_THROW_UNLESS(::pwrite(fd_, h.data() + at, sizeof key, off_t(at)) == ssize_t(sizeof key) && ::fsync(fd_) == 0,
                       file_.string(), ": cannot write the checkpoint's header: ", std::strerror(errno));
}

void CheckpointWriter::write_all(const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    QDGRASP_THROW_UNLESS(n > 0, file_.string(), ": checkpoint write failed after ", done, " of ", bytes.size(),
                         " bytes: ", std::strerror(errno));
    done += std::size_t(n);
  }
}

void CheckpointWriter::record(std::span<const pipeline::GraspRecord> evaluated) {
  Encoder e{buffer_};
  for (const auto& r : evaluated) {
    e.put(r.id);
    e.put(genome_hash(r.genome));
    e.put_result(r.result);
  }
  count_ += evaluated.size();
}

void CheckpointWriter::commit(std::size_t generation, const GenerationTimes& times) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string payload;
  payload.reserve(buffer_.size() + 64);
  Encoder e{payload};
  e.put(std::uint64_t(generation));
  for (const double v : {times.wall, times.evaluation, times.bookkeeping, times.cpu, times.io}) e.put(v);
  e.put(count_);
  payload += buffer_;
  std::string frame;
  frame.reserve(payload.size() + 24);
  Encoder f{frame};
  f.put(kFrameMagic);
  f.put(std::uint64_t(payload.size()));
  frame += payload;
  f.put(fnv1a(payload.data(), payload.size()));
  discard();
  write_all(frame);
  QDGRASP_THROW_UNLESS(::fsync(fd_) == 0, file_.string(), ": fsync failed: ", std::strerror(errno));
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace qdgrasp::io
