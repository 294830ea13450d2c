// Uses the installed SDK: a down server must give an error value, not a crash.
#include <cstdio>

#include "client_sdk/client.h"

int main() {
  skygvins::api::ClientOptions o;
  o.server_url = "http://127.0.0.1:1";
  o.max_attempts = 1;
  auto r = skygvins::api::Client(o).robots();
  std::printf("%s\n", r.ok() ? "unexpected success" : r.error().ToString().c_str());
  return r.ok() ? 1 : 0;
}
