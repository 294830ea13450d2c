// skygvins-server --config FILE
// DDS readers -> per-robot estimator workers -> HTTP/JSON API. Prints "listening on http://HOST:PORT"
// once ready; SIGTERM/SIGINT stop it cleanly (exit code 0) within 2 s.
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>
#include <thread>

#include <pthread.h>

#include "server/auth.h"
#include "server/config.h"
#include "server/dds_ingest.h"
#include "server/estimator_port.h"
#include "server/event_hub.h"
#include "server/fleet.h"
#include "server/http_api.h"

namespace {

int Usage() {
  std::cerr << "usage: skygvins-server --config FILE [--check]\n"
               "  --check   validate the configuration and the token, then exit\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace skygvins::server;
  std::string config_path;
  bool check_only = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--config" && i + 1 < argc) config_path = argv[++i];
    else if (a == "--check") check_only = true;
    else return Usage();
  }
  if (config_path.empty()) return Usage();

  // Block the stop signals in every thread; one thread waits for them with sigwait.
  sigset_t sigs;
  sigemptyset(&sigs);
  sigaddset(&sigs, SIGTERM);
  sigaddset(&sigs, SIGINT);
  pthread_sigmask(SIG_BLOCK, &sigs, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  ServerConfig config;
  if (std::string e = LoadConfigFile(config_path, &config); !e.empty()) {
    std::cerr << "skygvins-server: " << e << "\n";
    return 1;
  }
  std::string error;
  const std::string token = LoadToken(config.auth, &error);
  if (token.empty()) {
    std::cerr << "skygvins-server: " << error << "\n";  // never prints the token itself
    return 1;
  }
  if (check_only) {
    std::cout << "configuration ok\n";
    return 0;
  }
  Authenticator auth(token, config.auth.session_ttl_s);
  EventHub hub;
  Fleet fleet(config, &hub, MakeEstimatorPort);
  auto ingest = DdsIngest::Start(config, &fleet, &error);
  if (!ingest) {
    std::cerr << "skygvins-server: " << error << "\n";
    return 1;
  }
  HttpDeps deps;
  deps.config = &config;
  deps.fleet = &fleet;
  deps.hub = &hub;
  deps.auth = &auth;
  DdsIngest* ing = ingest.get();
  deps.service_components = [ing, &config]() {
    skygvins::api::HealthComponent c;
    c.name = "dds";
    c.message = std::string("domain ") + std::to_string(config.dds.domain_id) + " over " + skygvins::dds::TransportName(config.dds.transport);
    c.values["domain_id"] = config.dds.domain_id;
    c.values["matched_writers"] = ing->MatchedWriters();
    c.values["samples"] = static_cast<double>(ing->samples());
    return std::vector<skygvins::api::HealthComponent>{c};
  };
  deps.ready = [] { return true; };
  HttpApi http(deps);
  if (!http.Bind(&error)) {
    std::cerr << "skygvins-server: " << error << "\n";
    return 1;
  }
  std::thread serve([&http] { http.Serve(); });
  std::cout << "listening on http://" << config.http.host << ":" << http.port() << std::endl;
  std::cerr << "skygvins-server: dds domain " << config.dds.domain_id << " (" << skygvins::dds::TransportName(config.dds.transport)
            << "), http " << config.http.host << ":" << http.port() << ", web root '" << ResolveWebRoot(config.http.web_root) << "'\n";

  int sig = 0;
  sigwait(&sigs, &sig);
  std::cerr << "skygvins-server: " << (sig == SIGTERM ? "SIGTERM" : "SIGINT") << ", stopping\n";
  // Order: stop accepting HTTP (SSE streams end), stop DDS callbacks, stop workers.
  http.Stop();
  serve.join();
  ingest->Stop();
  fleet.StopAll();
  std::cerr << "skygvins-server: stopped\n";
  return 0;
}
