// Compiled as C++17: websocketpp 0.8 does not build as C++20. Its types stay in this file.
#define ASIO_STANDALONE
#define _WEBSOCKETPP_CPP11_STL_
#include "host/live_server.hpp"

#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <cstring>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/error.hpp"
#include "web_assets.hpp"

namespace thermomap::host {
namespace {

using Server = websocketpp::server<websocketpp::config::asio>;
using Handle = websocketpp::connection_hdl;
constexpr const char* kSubprotocol = "foxglove.websocket.v1";
constexpr std::size_t kMaxClientMessage = 64 * 1024;

struct Client {
  std::map<std::uint32_t, std::uint32_t> channelOf;  // subscription id -> channel id
};

struct Message {
  std::uint32_t channel;
  std::uint64_t stamp;
  std::string payload;
};

// The binary messageData frame: opcode 1, subscription id (uint32 LE), timestamp (uint64 LE), payload.
std::string messageData(std::uint32_t subscription, std::uint64_t stamp, const std::string& payload) {
  std::string frame(13 + payload.size(), '\0');
  frame[0] = 1;
  for (int k = 0; k < 4; ++k) frame[std::size_t(1 + k)] = char((subscription >> (8 * k)) & 0xffu);
  for (int k = 0; k < 8; ++k) frame[std::size_t(5 + k)] = char((stamp >> (8 * k)) & 0xffu);
  std::memcpy(&frame[13], payload.data(), payload.size());
  return frame;
}

// The token a request carries: ?token=T in its resource, or an "Authorization: Bearer T" header.
bool carriesToken(const std::string& resource, const std::string& authorization, const std::string& token) {
  if (token.empty()) return true;
  if (authorization == "Bearer " + token) return true;
  const std::size_t q = resource.find('?');
  if (q == std::string::npos) return false;
  std::string query = resource.substr(q + 1);
  std::size_t start = 0;
  while (start <= query.size()) {
    const std::size_t end = std::min(query.find('&', start), query.size());
    if (query.compare(start, end - start, "token=" + token) == 0 && end - start == token.size() + 6) return true;
    start = end + 1;
  }
  return false;
}

std::string pathOf(const std::string& resource) { return resource.substr(0, resource.find('?')); }

}  // namespace

void parseServeAddress(const std::string& text, LiveServerOptions& o) {
  const std::size_t colon = text.rfind(':');
  const std::string address = colon == std::string::npos ? std::string() : text.substr(0, colon);
  const std::string port = colon == std::string::npos ? text : text.substr(colon + 1);
  char* end = nullptr;
  const long p = std::strtol(port.c_str(), &end, 10);
  if (port.empty() || *end != '\0' || p < 0 || p > 65535)
    throw UsageError("--serve: '" + text + "' is not [ADDR:]PORT (a port 0..65535; 0: any free one)");
  o.port = static_cast<unsigned short>(p);
  if (!address.empty()) o.address = address;
}

struct LiveServer::Impl {
  LiveServerOptions o;
  std::vector<LiveChannel> channels;
  Server server;
  std::thread thread;
  unsigned short port = 0;
  mutable std::mutex mutex;  // counters, and the client count the caller reads
  LiveServerCounters counts;
  std::size_t openClients = 0;
  // On the server's thread only:
  std::map<Handle, Client, std::owner_less<Handle>> clients;
  std::map<std::uint32_t, std::vector<std::shared_ptr<const Message>>> latched;

  void count(std::uint64_t LiveServerCounters::*field, std::uint64_t n = 1) {
    std::lock_guard<std::mutex> lock(mutex);
    counts.*field += n;
  }

  bool hasChannel(std::uint32_t id) const {
    for (const LiveChannel& c : channels)
      if (c.id == id) return true;
    return false;
  }

  void send(Handle h, std::uint32_t subscription, const Message& m) {
    asio::error_code ec;
    Server::connection_ptr con = server.get_con_from_hdl(h, ec);
    if (ec) return;
    if (con->get_buffered_amount() > o.maxPendingBytes) {  // a stalled client: dropped for it
      count(&LiveServerCounters::dropped);
      return;
    }
    const std::string frame = messageData(subscription, m.stamp, m.payload);
    con->send(frame.data(), frame.size(), websocketpp::frame::opcode::binary);
    count(&LiveServerCounters::sent);
  }

  std::string hello() const {
    nlohmann::json info = {{"op", "serverInfo"}, {"name", o.name}, {"capabilities", nlohmann::json::array()},
                           {"supportedEncodings", nlohmann::json::array()}, {"metadata", nlohmann::json::object()}};
    return info.dump();
  }

  std::string advertise() const {
    nlohmann::json list = nlohmann::json::array();
    for (const LiveChannel& c : channels)
      list.push_back({{"id", c.id}, {"topic", c.topic}, {"encoding", "json"}, {"schemaName", c.schemaName},
                      {"schema", c.schema}, {"schemaEncoding", "jsonschema"}});
    return nlohmann::json{{"op", "advertise"}, {"channels", list}}.dump();
  }

  bool validate(Handle h) {
    Server::connection_ptr con = server.get_con_from_hdl(h);
    if (!carriesToken(con->get_resource(), con->get_request_header("Authorization"), o.token)) {
      count(&LiveServerCounters::unauthorized);
      con->set_status(websocketpp::http::status_code::unauthorized);
      return false;
    }
    const std::vector<std::string>& asked = con->get_requested_subprotocols();
    if (std::find(asked.begin(), asked.end(), kSubprotocol) == asked.end()) {
      count(&LiveServerCounters::refused);
      con->set_status(websocketpp::http::status_code::bad_request, std::string("subprotocol ") + kSubprotocol + " required");
      return false;
    }
    if (clients.size() >= o.maxClients) {
      count(&LiveServerCounters::refused);
      con->set_status(websocketpp::http::status_code::service_unavailable, "too many clients");
      return false;
    }
    con->select_subprotocol(kSubprotocol);
    return true;
  }

  void http(Handle h) {
    Server::connection_ptr con = server.get_con_from_hdl(h);
    count(&LiveServerCounters::httpRequests);
    if (!carriesToken(con->get_resource(), con->get_request_header("Authorization"), o.token)) {
      count(&LiveServerCounters::unauthorized);
      con->set_status(websocketpp::http::status_code::unauthorized);
      con->set_body("401: a token is required (?token=T or Authorization: Bearer T)\n");
      return;
    }
    const WebAsset* asset = con->get_request().get_method() == "GET" ? findWebAsset(pathOf(con->get_resource())) : nullptr;
    if (!asset) {
      count(&LiveServerCounters::notFound);
      con->set_status(websocketpp::http::status_code::not_found);
      con->set_body("404: not found\n");
      return;
    }
    con->set_status(websocketpp::http::status_code::ok);
    con->append_header("Content-Type", asset->contentType);
    con->append_header("Cache-Control", "no-store");
    con->set_body(std::string(asset->bytes));
  }

  void open(Handle h) {
    clients[h] = Client{};
    {
      std::lock_guard<std::mutex> lock(mutex);
      ++counts.connections;
      openClients = clients.size();
    }
    asio::error_code ec;
    server.send(h, hello(), websocketpp::frame::opcode::text, ec);
    if (!ec) server.send(h, advertise(), websocketpp::frame::opcode::text, ec);
  }

  void message(Handle h, Server::message_ptr msg) {
    const auto it = clients.find(h);
    if (it == clients.end()) return;
    if (msg->get_opcode() != websocketpp::frame::opcode::text) {
      count(&LiveServerCounters::ignoredClientMessages);
      return;
    }
    const nlohmann::json j = nlohmann::json::parse(msg->get_payload(), nullptr, false);
    const std::string op = j.is_object() && j.contains("op") && j["op"].is_string() ? j["op"].get<std::string>() : "";
    if (op == "subscribe" && j.contains("subscriptions") && j["subscriptions"].is_array()) {
      for (const nlohmann::json& s : j["subscriptions"]) {
        if (!s.is_object() || !s.contains("id") || !s.contains("channelId") || !s["id"].is_number_unsigned() ||
            !s["channelId"].is_number_unsigned() || !hasChannel(s["channelId"].get<std::uint32_t>())) {
          count(&LiveServerCounters::ignoredClientMessages);
          continue;
        }
        const std::uint32_t id = s["id"].get<std::uint32_t>(), channel = s["channelId"].get<std::uint32_t>();
        it->second.channelOf[id] = channel;
        for (const std::shared_ptr<const Message>& m : latched[channel]) send(h, id, *m);
      }
    } else if (op == "unsubscribe" && j.contains("subscriptionIds") && j["subscriptionIds"].is_array()) {
      for (const nlohmann::json& id : j["subscriptionIds"])
        if (id.is_number_unsigned()) it->second.channelOf.erase(id.get<std::uint32_t>());
    } else {
      count(&LiveServerCounters::ignoredClientMessages);
    }
  }

  void broadcast(const std::shared_ptr<const Message>& m, bool keep) {
    if (keep) latched[m->channel].push_back(m);
    for (auto& [h, c] : clients)
      for (const auto& [subscription, channel] : c.channelOf)
        if (channel == m->channel) send(h, subscription, *m);
  }

  void closed(Handle h, bool byError) {
    clients.erase(h);
    std::lock_guard<std::mutex> lock(mutex);
    openClients = clients.size();
    if (byError) ++counts.closedByError;
  }
};

LiveServer::LiveServer(LiveServerOptions options, std::vector<LiveChannel> channels) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.o = std::move(options);
  s.channels = std::move(channels);
  s.server.clear_access_channels(websocketpp::log::alevel::all);
  s.server.clear_error_channels(websocketpp::log::elevel::all);
  s.server.init_asio();
  s.server.set_reuse_addr(true);
  s.server.set_max_message_size(kMaxClientMessage);
  s.server.set_validate_handler([&s](Handle h) { return s.validate(h); });
  s.server.set_http_handler([&s](Handle h) { s.http(h); });
  s.server.set_open_handler([&s](Handle h) { s.open(h); });
  s.server.set_message_handler([&s](Handle h, Server::message_ptr m) { s.message(h, m); });
  s.server.set_close_handler([&s](Handle h) {
    asio::error_code ec;
    Server::connection_ptr con = s.server.get_con_from_hdl(h, ec);
    const bool error = !ec && con->get_remote_close_code() != websocketpp::close::status::normal &&
                       con->get_remote_close_code() != websocketpp::close::status::going_away;
    s.closed(h, error);
  });
  s.server.set_fail_handler([&s](Handle h) { s.closed(h, true); });
  asio::error_code ec;
  const asio::ip::address address = asio::ip::make_address(s.o.address, ec);
  if (ec) throw InputError("--serve: '" + s.o.address + "' is not an IP address");
  s.server.listen(asio::ip::tcp::endpoint(address, s.o.port), ec);
  if (ec) throw InputError("--serve: cannot listen on " + s.o.address + ":" + std::to_string(s.o.port) + ": " + ec.message());
  s.port = s.server.get_local_endpoint(ec).port();
  s.server.start_accept();
  s.thread = std::thread([&s] { s.server.run(); });
}

LiveServer::~LiveServer() {
  Impl& s = *impl_;
  asio::post(s.server.get_io_service(), [&s] {
    asio::error_code ec;
    s.server.stop_listening(ec);
    for (auto& [h, c] : s.clients) s.server.close(h, websocketpp::close::status::going_away, "server stopping", ec);
  });
  // Give the closes a moment to go out, then stop the loop.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  s.server.stop();
  if (s.thread.joinable()) s.thread.join();
}

unsigned short LiveServer::port() const { return impl_->port; }

void LiveServer::publish(std::uint32_t channel, std::uint64_t stampNs, std::string payload, bool latched) {
  auto m = std::make_shared<const Message>(Message{channel, stampNs, std::move(payload)});
  Impl* s = impl_.get();
  asio::post(s->server.get_io_service(), [s, m, latched] { s->broadcast(m, latched); });
}

LiveServerCounters LiveServer::counters() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->counts;
}

std::size_t LiveServer::clients() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->openClients;
}

}  // namespace thermomap::host
