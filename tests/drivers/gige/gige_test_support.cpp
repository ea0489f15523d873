// Network namespaces, fake cameras and child processes for the GigE Vision driver tests.
#include "tests/drivers/gige/gige_test_support.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <arv.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <thread>

#include <opencv2/core.hpp>

extern char** environ;

namespace evigrid::testing {

namespace {

constexpr const char* kChildEnv = "EVIGRID_NETNS_CHILD";

/// Deletes the namespace (and stops what we left running in it) when it goes out of scope.
class NetnsGuard {
 public:
  explicit NetnsGuard(std::string name) : name_(std::move(name)) {}
  ~NetnsGuard() {
    // Only processes this test started can live in its namespace; stop them by pid.
    std::string pids;
    run_command("ip netns pids " + name_, &pids);
    std::size_t pos = 0;
    while (pos < pids.size()) {
      const std::size_t end = pids.find('\n', pos);
      const std::string line = pids.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
      if (!line.empty()) {
        const pid_t pid = static_cast<pid_t>(std::atol(line.c_str()));
        if (pid > 1) ::kill(pid, SIGKILL);
      }
      if (end == std::string::npos) break;
      pos = end + 1;
    }
    run_command("ip netns del " + name_);
  }
  NetnsGuard(const NetnsGuard&) = delete;
  NetnsGuard& operator=(const NetnsGuard&) = delete;

 private:
  std::string name_;
};

}  // namespace

int run_command(const std::string& cmd, std::string* output) {
  std::FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return -1;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) {
    if (output != nullptr) output->append(buf.data(), n);
  }
  const int status = ::pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

bool in_netns_child() { return std::getenv(kChildEnv) != nullptr; }

std::string netns_unavailable() {
  if (::geteuid() != 0) return "needs root to create a network namespace (ip netns add); skipped";
  if (run_command("ip netns list") != 0) return "`ip netns` is unavailable on this machine; skipped";
  return "";
}

void rerun_current_test_in_netns() {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  static std::atomic<int> counter{0};
  const std::string ns = "evigrid-gige-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  std::string out;
  if (run_command("ip netns add " + ns, &out) != 0) {
    GTEST_SKIP() << "cannot create network namespace " << ns << ": " << out;
  }
  NetnsGuard guard(ns);
  const std::string exec = "ip netns exec " + ns + " ";
  for (const std::string& cmd : {exec + "ip link set lo up", exec + "ip addr add 127.0.0.2/8 dev lo"}) {
    out.clear();
    ASSERT_EQ(run_command(cmd, &out), 0) << cmd << ": " << out;
  }
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  const std::string filter = std::string(info->test_suite_name()) + "." + info->name();
  out.clear();
  const int rc = run_command(exec + "env " + kChildEnv + "=1 " + self + " --gtest_filter=" + filter, &out);
  EXPECT_EQ(rc, 0) << "the test failed inside namespace " << ns << ":\n" << out;
  if (rc == 0 && out.find("[  SKIPPED ]") != std::string::npos) {
    GTEST_SKIP() << "skipped inside the namespace:\n" << out;
  }
}

// --- served images ------------------------------------------------------------------------------

std::uint64_t stamp_of(const cv::Mat& img) {
  std::uint64_t v = 0;
  std::memcpy(&v, img.ptr<std::uint8_t>(0), sizeof v);
  return v;
}
std::uint32_t exposure_of(const cv::Mat& img) {
  std::uint32_t v = 0;
  std::memcpy(&v, img.ptr<std::uint8_t>(0) + 8, sizeof v);
  return v;
}
std::uint32_t gain_of(const cv::Mat& img) {
  std::uint32_t v = 0;
  std::memcpy(&v, img.ptr<std::uint8_t>(0) + 12, sizeof v);
  return v;
}

namespace {
void fill_trampoline(ArvBuffer* buffer, void* self, guint32 exposure_us, guint32 gain,
                     ArvPixelFormat pixel_format) {
  static_cast<FakeCamera*>(self)->on_fill(buffer, exposure_us, gain, pixel_format);
}
}  // namespace

FakeCamera::FakeCamera(const std::string& address, const std::string& serial, cv::Mat image)
    : image_(std::move(image)) {
  ArvGvFakeCamera* cam = arv_gv_fake_camera_new(address.c_str(), serial.c_str());
  gv_camera_ = cam;
  arv_fake_camera_set_fill_pattern(arv_gv_fake_camera_get_fake_camera(cam),
                                   &fill_trampoline, this);
}

FakeCamera::~FakeCamera() {
  auto* cam = static_cast<ArvGvFakeCamera*>(gv_camera_);
  g_object_unref(cam);  // joins its thread
}

bool FakeCamera::running() const {
  return arv_gv_fake_camera_is_running(static_cast<ArvGvFakeCamera*>(gv_camera_)) != 0;
}

void FakeCamera::set_packet_loss(double ratio) {
  g_object_set(gv_camera_, "gvsp-lost-packet-ratio", ratio, nullptr);
}

std::vector<FillRecord> FakeCamera::fills() const {
  std::lock_guard lock(mutex_);
  return fills_;
}

void FakeCamera::on_fill(void* buffer_ptr, std::uint32_t exposure_us, std::uint32_t gain,
                         std::uint32_t pixel_format) {
  auto* buffer = static_cast<ArvBuffer*>(buffer_ptr);
  FakeCamera* self = this;
  const int w = arv_buffer_get_image_width(buffer);
  const int h = arv_buffer_get_image_height(buffer);
  auto* data = static_cast<std::uint8_t*>(const_cast<void*>(arv_buffer_get_data(buffer, nullptr)));
  if (data == nullptr || w <= 0 || h <= 0) return;
  cv::Mat dst(h, w, CV_8UC1, data);
  for (int y = 1; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      dst.at<std::uint8_t>(y, x) = self->image_.at<std::uint8_t>(y % self->image_.rows, x % self->image_.cols);
    }
  }
  FillRecord r;
  r.timestamp_ns = arv_buffer_get_timestamp(buffer);
  r.exposure_us = exposure_us;
  r.gain = gain;
  r.pixel_format = pixel_format;
  r.width = w;
  r.height = h;
  std::memset(data, 0, static_cast<std::size_t>(w));
  std::memcpy(data, &r.timestamp_ns, 8);
  std::memcpy(data + 8, &exposure_us, 4);
  std::memcpy(data + 12, &gain, 4);
  std::lock_guard lock(self->mutex_);
  self->fills_.push_back(r);
}

// --- child processes ----------------------------------------------------------------------------

ChildProcess::ChildProcess(std::vector<std::string> argv, const std::string& log) {
  std::vector<char*> args;
  for (std::string& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  ::posix_spawn_file_actions_init(&actions);
  if (!log.empty()) {
    ::posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  }
  if (::posix_spawnp(&pid_, args[0], &actions, nullptr, args.data(), environ) != 0) pid_ = -1;
  ::posix_spawn_file_actions_destroy(&actions);
}

ChildProcess::~ChildProcess() { kill(); }

int ChildProcess::interrupt_and_wait(std::chrono::seconds limit) {
  if (pid_ <= 0) return -1;
  ::kill(pid_, SIGINT);
  const auto deadline = std::chrono::steady_clock::now() + limit;
  int status = 0;
  while (::waitpid(pid_, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill();
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  pid_ = -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void ChildProcess::kill() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGKILL);
  int status = 0;
  ::waitpid(pid_, &status, 0);
  pid_ = -1;
}

namespace {
/// True when something holds UDP `address`:3956 (the GVCP port): a camera is listening.
bool gvcp_port_taken(const std::string& address) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return false;
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(3956);
  ::inet_pton(AF_INET, address.c_str(), &sa.sin_addr);
  const bool taken = ::bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) != 0 && errno == EADDRINUSE;
  ::close(fd);
  return taken;
}
}  // namespace

std::unique_ptr<ChildProcess> start_fake_camera_process(const std::string& address, int loss_per_thousand) {
  std::vector<std::string> argv = {"arv-fake-gv-camera-0.8", "-i", address};
  if (loss_per_thousand > 0) {
    argv.emplace_back("-r");
    argv.push_back(std::to_string(loss_per_thousand));
  }
  auto child = std::make_unique<ChildProcess>(argv);
  if (child->pid() <= 0) return nullptr;
  if (!wait_for([&] { return gvcp_port_taken(address); }, std::chrono::seconds(10))) return nullptr;
  return child;
}

bool wait_for(const std::function<bool()>& done, std::chrono::milliseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return done();
}

cv::Mat random_texture(int width, int height, std::uint64_t seed) {
  cv::Mat img(height, width, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  return img;
}

}  // namespace evigrid::testing
