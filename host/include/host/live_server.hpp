#pragma once
// A Foxglove WebSocket server (subprotocol foxglove.websocket.v1) with an HTTP front for the
// project's own viewer page, in the process, on its own thread (websocketpp on standalone asio).
// Every client gets `serverInfo` and the channels' `advertise`; its `subscribe` and
// `unsubscribe` are honoured, anything else it sends is ignored and counted. A channel's latched
// messages (the whole map of a finished run) go to each new subscriber first, then what is
// published. publish() never waits: a client with more than maxPendingBytes unsent has the
// message dropped for it (counted), so a stalled client costs the mapping nothing.
// Safe by default: it binds 127.0.0.1 unless told otherwise; with a token every HTTP request and
// WebSocket upgrade must carry it (`?token=T`, or an `Authorization: Bearer T` header), else 401;
// only the embedded assets are served (any other path, traversal included, 404); at most
// maxClients WebSocket clients (the next is refused, 503); a client message above 64 KiB, a
// malformed frame or a dropped connection closes that connection only.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace thermomap::host {

struct LiveServerOptions {
  std::string address = "127.0.0.1";
  unsigned short port = 8080;  // 0: an ephemeral port (port() tells which)
  std::string token;           // empty: none required
  std::size_t maxClients = 8;
  std::size_t maxPendingBytes = std::size_t(64) << 20;
  std::string name = "thermomap";
};

// "[ADDR:]PORT" -> address and port (UsageError naming --serve otherwise).
void parseServeAddress(const std::string& text, LiveServerOptions& options);

struct LiveChannel {
  std::uint32_t id = 0;
  std::string topic, schemaName, schema;  // JSON-encoded messages, schema a JSON Schema
};

struct LiveServerCounters {
  std::uint64_t connections = 0, refused = 0, unauthorized = 0, notFound = 0, httpRequests = 0;
  std::uint64_t ignoredClientMessages = 0, closedByError = 0, sent = 0, dropped = 0;
};

class LiveServer {
 public:
  // Binds and starts serving; InputError naming the address when it cannot bind.
  LiveServer(LiveServerOptions options, std::vector<LiveChannel> channels);
  ~LiveServer();  // closes every connection and stops
  LiveServer(const LiveServer&) = delete;
  LiveServer& operator=(const LiveServer&) = delete;

  unsigned short port() const;
  // A message on a channel, stamped in ns; latched ones also go to every later subscriber.
  void publish(std::uint32_t channel, std::uint64_t stampNs, std::string payload, bool latched = false);
  LiveServerCounters counters() const;
  std::size_t clients() const;  // WebSocket clients connected now

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap::host
