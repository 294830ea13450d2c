// skygvins-cli: query a skygvins-server from the command line.
//   skygvins-cli pose|satellites|health|robots|watch [ROBOT] --server URL [--token T | --token-file F]
//                [--json] [--timeout-ms N] [--count N]
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "client_sdk/api_json.h"
#include "client_sdk/client.h"

namespace {

using namespace skygvins::api;

int Usage() {
  std::cerr << "usage: skygvins-cli pose|satellites|health|robots|watch [ROBOT_ID] --server URL\n"
               "         [--token TOKEN | --token-file FILE] [--json] [--timeout-ms N] [--count N]\n"
               "  the token may also come from $SKYGVINS_TOKEN\n"
               "  watch prints stream events until --count events (default: until interrupted)\n";
  return 2;
}

int Fail(const Error& e) {
  std::cerr << "skygvins-cli: " << e.ToString() << "\n";
  return 1;
}

void PrintPose(const Pose& p) {
  std::printf("%-12s t=%.3f s  state=%-12s valid=%d", p.robot_id.c_str(), p.t_ns * 1e-9, p.state.c_str(), p.valid);
  if (p.global) std::printf("  lat=%.7f lon=%.7f h=%.2f", p.lat_deg, p.lon_deg, p.height_m);
  std::printf("  enu=(%.2f, %.2f, %.2f)  age=%.2f s\n", p.p_enu_m[0], p.p_enu_m[1], p.p_enu_m[2], p.age_s);
}

void PrintHealth(const RobotHealth& h) {
  std::printf("robot %s: %s  state=%s%s%s\n", h.robot_id.c_str(), LevelName(h.level), h.state.c_str(),
              h.waiting_for.empty() ? "" : "  waiting for: ", h.waiting_for.c_str());
  for (const auto& c : h.components) {
    std::printf("  %-10s %-6s %s\n", c.name.c_str(), LevelName(c.level), c.message.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return Usage();
  std::string cmd = argv[1], robot, token_file;
  ClientOptions o;
  if (const char* t = std::getenv("SKYGVINS_TOKEN")) o.token = t;
  bool json_out = false;
  long count = -1;
  for (int i = 2; i < argc; ++i) {
    std::string a = argv[i];
    auto need = [&](const char* name) -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "skygvins-cli: " << name << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--server") o.server_url = need("--server");
    else if (a == "--token") o.token = need("--token");
    else if (a == "--token-file") token_file = need("--token-file");
    else if (a == "--json") json_out = true;
    else if (a == "--timeout-ms") o.read_timeout = std::chrono::milliseconds(std::atol(need("--timeout-ms").c_str()));
    else if (a == "--count") count = std::atol(need("--count").c_str());
    else if (a == "-h" || a == "--help") return Usage();
    else if (!a.empty() && a[0] == '-') { std::cerr << "skygvins-cli: unknown option " << a << "\n"; return Usage(); }
    else if (robot.empty()) robot = a;
    else return Usage();
  }
  if (!token_file.empty()) {
    std::ifstream f(token_file);
    if (!f || !std::getline(f, o.token)) { std::cerr << "skygvins-cli: cannot read token file " << token_file << "\n"; return 1; }
  }
  Client c(o);
  if (cmd == "robots") {
    auto r = c.robots();
    if (!r) return Fail(r.error());
    if (json_out) { std::cout << ToJson(r.value()) << "\n"; return 0; }
    std::printf("%-16s %-12s %-6s %14s %10s\n", "ROBOT", "STATE", "LEVEL", "T [s]", "SEEN [s]");
    for (const auto& x : r.value()) {
      std::printf("%-16s %-12s %-6s %14.3f %10.2f\n", x.robot_id.c_str(), x.state.c_str(), LevelName(x.level), x.t_ns * 1e-9, x.last_seen_s);
    }
    return 0;
  }
  if (cmd == "health") {
    if (robot.empty()) {
      auto r = c.health();
      if (!r) return Fail(r.error());
      if (json_out) { std::cout << ToJson(r.value()) << "\n"; return 0; }
      std::printf("service: %s  uptime %.0f s\n", LevelName(r.value().level), r.value().uptime_s);
      for (const auto& comp : r.value().components) std::printf("  %-10s %-6s %s\n", comp.name.c_str(), LevelName(comp.level), comp.message.c_str());
      for (const auto& h : r.value().robots) PrintHealth(h);
      return 0;
    }
    auto r = c.health(robot);
    if (!r) return Fail(r.error());
    if (json_out) std::cout << ToJson(r.value()) << "\n"; else PrintHealth(r.value());
    return 0;
  }
  if (cmd == "pose" || cmd == "satellites") {
    if (robot.empty()) { std::cerr << "skygvins-cli: " << cmd << " needs a ROBOT_ID\n"; return 2; }
    if (cmd == "pose") {
      auto r = c.pose(robot);
      if (!r) return Fail(r.error());
      if (json_out) std::cout << ToJson(r.value()) << "\n"; else PrintPose(r.value());
      return 0;
    }
    auto r = c.satellites(robot);
    if (!r) return Fail(r.error());
    if (json_out) { std::cout << ToJson(r.value()) << "\n"; return 0; }
    const auto& l = r.value();
    std::printf("robot %s  t=%.3f s  sky mask %s%s\n", l.robot_id.c_str(), l.t_ns * 1e-9, l.mask_valid ? "valid" : "invalid: ", l.mask_reason.c_str());
    std::printf("%-5s %7s %6s %8s %8s %-7s %-16s %4s %6s %9s\n", "SAT", "AZ", "EL", "U", "V", "VERDICT", "REASON", "USED", "C/N0", "RES [m]");
    for (const auto& s : l.satellites) {
      std::printf("%-5s %7.1f %6.1f %8.1f %8.1f %-7s %-16s %4s %6.1f ", s.sat.c_str(), s.az_deg, s.el_deg, s.u_px, s.v_px,
                  s.verdict.c_str(), s.reason.c_str(), s.used ? "yes" : "no", s.cn0_dbhz);
      if (s.residual_m) std::printf("%9.2f\n", *s.residual_m); else std::printf("%9s\n", "-");
    }
    return 0;
  }
  if (cmd == "watch") {
    std::mutex mu;
    std::condition_variable cv;
    long seen = 0;
    auto sub = c.subscribe(
        [&](const StreamEvent& e) {
          std::lock_guard<std::mutex> lock(mu);
          if (json_out) {
            if (e.pose) std::cout << "{\"event\":\"pose\",\"data\":" << ToJson(*e.pose) << "}\n";
            if (e.health) std::cout << "{\"event\":\"health\",\"data\":" << ToJson(*e.health) << "}\n";
          } else {
            if (e.pose) PrintPose(*e.pose);
            if (e.health) PrintHealth(*e.health);
          }
          std::cout.flush();
          std::fflush(stdout);
          ++seen;
          cv.notify_all();
        },
        [&](const Error& e) { std::cerr << "skygvins-cli: stream: " << e.ToString() << "\n"; }, robot);
    std::unique_lock<std::mutex> lock(mu);
    cv.wait(lock, [&] { return count >= 0 && seen >= count; });
    return 0;
  }
  return Usage();
}
