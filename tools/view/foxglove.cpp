// SPDX-License-Identifier: Apache-2.0
// The Foxglove WebSocket server (foxglove.h), protocol foxglove.websocket.v1:
//   server -> client, text: serverInfo, advertise, unadvertise, status (JSON);
//   server -> client, binary: 0x01 message data (u32 subscription, u64 time ns, payload),
//                             0x02 time (u64 ns); integers little endian;
//   client -> server, text: subscribe {subscriptions: [{id, channelId}]}, unsubscribe
//                           {subscriptionIds: [...]}; anything else gets a warning status.
// Every session's state lives on the one network thread; the public calls post to it.
#include "corral/view/foxglove.h"

#include <algorithm>
#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <deque>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <thread>

namespace corral::foxglove {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using nlohmann::json;

namespace {

const char* const kSubprotocol = "foxglove.websocket.v1";
constexpr std::uint8_t kOpMessageData = 0x01;
constexpr std::uint8_t kOpTime = 0x02;
constexpr int kStatusWarning = 1;

template <class T>
void put_le(std::string& out, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i)
    out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

json channel_json(std::uint32_t id, const ChannelSpec& c) {
  return {{"id", id},
          {"topic", c.topic},
          {"encoding", c.encoding},
          {"schemaName", c.schema_name},
          {"schema", c.schema},
          {"schemaEncoding", c.schema_encoding}};
}

struct Frame {
  std::shared_ptr<const std::string> bytes;
  bool binary = false;
};

/// A message data frame: opcode, subscription, time, payload.
Frame message_frame(std::uint32_t sub, std::uint64_t log_time_ns, const std::string& payload) {
  auto f = std::make_shared<std::string>();
  f->reserve(13 + payload.size());
  f->push_back(static_cast<char>(kOpMessageData));
  put_le(*f, sub);
  put_le(*f, log_time_ns);
  *f += payload;
  return {std::move(f), true};
}

}  // namespace

class Session;

struct Server::Impl {
  ServerOptions opt;
  std::atomic<std::size_t> clients{0};
  std::atomic<std::size_t> subscriptions{0};
  std::atomic<std::uint64_t> dropped{0};
  asio::io_context io{1};
  asio::executor_work_guard<asio::io_context::executor_type> work{io.get_executor()};
  tcp::acceptor acc{io};
  std::atomic<std::uint32_t> next_channel{1};
  std::map<std::uint32_t, ChannelSpec> channels;  // network thread only
  // Per channel its newest messages (ChannelSpec::history): time and payload.
  using Kept = std::deque<std::pair<std::uint64_t, std::shared_ptr<const std::string>>>;
  std::map<std::uint32_t, Kept> history;  // network thread only
  // Every connection, from accept (its upgrade may still be under way): network thread only.
  std::set<std::shared_ptr<Session>> sessions;
  std::thread thread;

  explicit Impl(ServerOptions o) : opt(std::move(o)) {}
  void accept();
  void remove(const std::shared_ptr<Session>& s);
};

/// One client: the HTTP upgrade (with the subprotocol), then its subscriptions and a
/// bounded queue of frames written one at a time.
class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket s, Server::Impl& impl) : stream_(std::move(s)), impl_(impl) {}

  void start() {
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(stream_, buf_, req_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) {
                       if (ec) return self->impl_.remove(self);
                       self->upgrade();
                     });
  }

  void send(Frame f) {
    if (!ready_ || closed_) return;
    if (q_.size() >= std::max<std::size_t>(2, impl_.opt.client_queue)) {
      q_.erase(q_.begin() + 1);  // the oldest not yet being written
      ++impl_.dropped;
    }
    q_.push_back(std::move(f));
    if (q_.size() == 1) write_next();
  }
  void send_text(const json& j) { send({std::make_shared<const std::string>(j.dump()), false}); }

  /// The subscriptions to channel `id`.
  const std::vector<std::uint32_t>* subscribers(std::uint32_t channel) const {
    const auto it = by_channel_.find(channel);
    return it == by_channel_.end() ? nullptr : &it->second;
  }
  void drop_channel(std::uint32_t channel) {
    const auto it = by_channel_.find(channel);
    if (it == by_channel_.end()) return;
    for (auto sub : it->second) subs_.erase(sub);
    impl_.subscriptions -= it->second.size();
    by_channel_.erase(it);
  }
  std::size_t subscription_count() const { return subs_.size(); }
  bool ready() const { return ready_; }

  void close() {
    if (closed_) return;
    closed_ = true;
    beast::error_code ignored;
    if (ws_)
      beast::get_lowest_layer(*ws_).socket().close(ignored);
    else
      stream_.socket().close(ignored);
  }

 private:
  void upgrade() {
    if (!websocket::is_upgrade(req_)) {
      auto res = std::make_shared<http::response<http::string_body>>(http::status::upgrade_required,
                                                                     req_.version());
      res->set(http::field::content_type, "text/plain");
      res->body() = std::string("a Foxglove WebSocket server (") + kSubprotocol + ")\n";
      res->prepare_payload();
      http::async_write(stream_, *res,
                        [self = shared_from_this(), res](beast::error_code, std::size_t) {
                          self->impl_.remove(self);
                        });
      return;
    }
    const bool offered =
        std::string(req_[http::field::sec_websocket_protocol]).find(kSubprotocol) !=
        std::string::npos;
    stream_.expires_never();
    ws_.emplace(std::move(stream_));
    ws_->set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_->set_option(websocket::stream_base::decorator([offered](websocket::response_type& res) {
      if (offered) res.set(http::field::sec_websocket_protocol, kSubprotocol);
      res.set(http::field::server, "corral foxglove");
    }));
    ws_->async_accept(req_, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return self->impl_.remove(self);
      self->ready_ = true;
      ++self->impl_.clients;
      self->greet();
      self->read_loop();
    });
  }

  void greet() {
    send_text({{"op", "serverInfo"},
               {"name", impl_.opt.name},
               {"capabilities", json::array({"time"})},
               {"supportedEncodings", json::array()},
               {"metadata", json::object()}});
    json chans = json::array();
    for (const auto& [id, c] : impl_.channels) chans.push_back(channel_json(id, c));
    if (!chans.empty()) send_text({{"op", "advertise"}, {"channels", chans}});
  }

  void read_loop() {
    ws_->async_read(in_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->impl_.remove(self);
      if (self->ws_->got_text()) self->on_text(beast::buffers_to_string(self->in_.data()));
      self->in_.consume(self->in_.size());
      self->read_loop();
    });
  }

  void warn(const std::string& m) {
    send_text({{"op", "status"}, {"level", kStatusWarning}, {"message", m}});
  }

  void on_text(const std::string& text) {
    const json j = json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string())
      return warn("not a JSON object with an op");
    const std::string op = j["op"];
    if (op == "subscribe" && j.contains("subscriptions") && j["subscriptions"].is_array()) {
      for (const auto& s : j["subscriptions"]) subscribe(s);
    } else if (op == "unsubscribe" && j.contains("subscriptionIds") &&
               j["subscriptionIds"].is_array()) {
      for (const auto& s : j["subscriptionIds"])
        if (s.is_number_unsigned()) unsubscribe(s.get<std::uint32_t>());
    } else {
      warn("unsupported op '" + op + "'");
    }
  }

  void subscribe(const json& s) {
    if (!s.is_object() || !s.contains("id") || !s.contains("channelId") ||
        !s["id"].is_number_unsigned() || !s["channelId"].is_number_unsigned())
      return warn("a subscription needs an id and a channelId");
    const auto id = s["id"].get<std::uint32_t>();
    const auto channel = s["channelId"].get<std::uint32_t>();
    if (!impl_.channels.count(channel)) return warn("no channel " + std::to_string(channel));
    if (subs_.count(id)) return warn("subscription " + std::to_string(id) + " exists");
    subs_[id] = channel;
    by_channel_[channel].push_back(id);
    ++impl_.subscriptions;
    // What the channel kept, first, in order; the live messages follow.
    const auto h = impl_.history.find(channel);
    if (h != impl_.history.end())
      for (const auto& [t, payload] : h->second) send(message_frame(id, t, *payload));
  }

  void unsubscribe(std::uint32_t id) {
    const auto it = subs_.find(id);
    if (it == subs_.end()) return;
    auto& v = by_channel_[it->second];
    v.erase(std::remove(v.begin(), v.end(), id), v.end());
    if (v.empty()) by_channel_.erase(it->second);
    subs_.erase(it);
    --impl_.subscriptions;
  }

  void write_next() {
    ws_->binary(q_.front().binary);
    ws_->async_write(asio::buffer(*q_.front().bytes),
                     [self = shared_from_this()](beast::error_code ec, std::size_t) {
                       if (ec) return self->impl_.remove(self);
                       self->q_.pop_front();
                       if (!self->q_.empty()) self->write_next();
                     });
  }

  beast::tcp_stream stream_;
  std::optional<websocket::stream<beast::tcp_stream>> ws_;
  Server::Impl& impl_;
  beast::flat_buffer buf_, in_;
  http::request<http::string_body> req_;
  std::deque<Frame> q_;
  std::map<std::uint32_t, std::uint32_t> subs_;                     // subscription -> channel
  std::map<std::uint32_t, std::vector<std::uint32_t>> by_channel_;  // channel -> subscriptions
  bool ready_ = false;  // the WebSocket handshake is done
  bool closed_ = false;
};

void Server::Impl::accept() {
  acc.async_accept([this](beast::error_code ec, tcp::socket s) {
    if (!ec) {
      auto session = std::make_shared<Session>(std::move(s), *this);
      sessions.insert(session);
      session->start();
    }
    if (acc.is_open()) accept();
  });
}

void Server::Impl::remove(const std::shared_ptr<Session>& s) {
  if (!sessions.erase(s)) return;
  if (s->ready()) --clients;
  subscriptions -= s->subscription_count();
  s->close();
}

Server::Server(ServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
  beast::error_code ec;
  const auto addr = asio::ip::make_address(impl_->opt.bind, ec);
  if (ec) throw ServerError("foxglove: bad address " + impl_->opt.bind);
  const tcp::endpoint ep(addr, static_cast<unsigned short>(impl_->opt.port));
  impl_->acc.open(ep.protocol(), ec);
  if (!ec) impl_->acc.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) impl_->acc.bind(ep, ec);
  if (!ec) impl_->acc.listen(asio::socket_base::max_listen_connections, ec);
  if (ec)
    throw ServerError("foxglove: cannot listen on " + impl_->opt.bind + ":" +
                      std::to_string(impl_->opt.port) + ": " + ec.message());
  port_ = impl_->acc.local_endpoint().port();
  impl_->accept();
  impl_->thread = std::thread([io = &impl_->io] { io->run(); });
}

Server::~Server() {
  asio::post(impl_->io, [impl = impl_.get()] {
    beast::error_code ignored;
    impl->acc.close(ignored);
    for (const auto& s : impl->sessions) s->close();
    impl->sessions.clear();
  });
  impl_->work.reset();
  if (impl_->thread.joinable()) impl_->thread.join();
}

std::size_t Server::clients() const {
  return impl_->clients.load();
}
std::size_t Server::subscriptions() const {
  return impl_->subscriptions.load();
}
std::uint64_t Server::dropped() const {
  return impl_->dropped.load();
}

std::uint32_t Server::add_channel(const ChannelSpec& c) {
  const std::uint32_t id = impl_->next_channel++;
  asio::post(impl_->io, [impl = impl_.get(), id, c] {
    impl->channels[id] = c;
    const json msg = {{"op", "advertise"}, {"channels", json::array({channel_json(id, c)})}};
    for (const auto& s : impl->sessions) s->send_text(msg);
  });
  return id;
}

void Server::remove_channel(std::uint32_t id) {
  asio::post(impl_->io, [impl = impl_.get(), id] {
    if (!impl->channels.erase(id)) return;
    impl->history.erase(id);
    const json msg = {{"op", "unadvertise"}, {"channelIds", json::array({id})}};
    for (const auto& s : impl->sessions) {
      s->drop_channel(id);
      s->send_text(msg);
    }
  });
}

void Server::publish(std::uint32_t id, std::uint64_t log_time_ns, const std::uint8_t* data,
                     std::size_t size) {
  auto payload = std::make_shared<const std::string>(reinterpret_cast<const char*>(data), size);
  asio::post(impl_->io, [impl = impl_.get(), id, log_time_ns, payload] {
    const auto c = impl->channels.find(id);
    if (c == impl->channels.end()) return;
    if (c->second.history > 0) {
      auto& kept = impl->history[id];
      kept.emplace_back(log_time_ns, payload);
      while (kept.size() > c->second.history) kept.pop_front();
    }
    for (const auto& s : impl->sessions) {
      const auto* subs = s->subscribers(id);
      if (!subs) continue;
      for (std::uint32_t sub : *subs) s->send(message_frame(sub, log_time_ns, *payload));
    }
  });
}

void Server::broadcast_time(std::uint64_t time_ns) {
  auto f = std::make_shared<std::string>();
  f->push_back(static_cast<char>(kOpTime));
  put_le(*f, time_ns);
  asio::post(impl_->io, [impl = impl_.get(), f = std::shared_ptr<const std::string>(f)] {
    for (const auto& s : impl->sessions) s->send({f, true});
  });
}

}  // namespace corral::foxglove
