// A Foxglove WebSocket client for the tests (websocketpp, on a thread of its own): it keeps
// every text and binary message the server sends, and sends text. Shared by the live server's
// tests and the foxglove_bridge component's.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#define ASIO_STANDALONE
#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

#include "hubot/live/server.hpp"

namespace hubot::live::testing {

using Client = websocketpp::client<websocketpp::config::asio_client>;

/// A client on its own thread that keeps what it receives.
class TestClient {
 public:
  explicit TestClient(std::uint16_t port,
                      const std::string& subprotocol = hubot::live::kSubprotocol) {
    c_.clear_access_channels(websocketpp::log::alevel::all);
    c_.clear_error_channels(websocketpp::log::elevel::all);
    c_.init_asio();
    c_.set_open_handler([this](websocketpp::connection_hdl h) {
      std::lock_guard<std::mutex> l(m_);
      handle_ = h;
      open_ = true;
      cv_.notify_all();
    });
    c_.set_fail_handler([this](websocketpp::connection_hdl) {
      std::lock_guard<std::mutex> l(m_);
      failed_ = true;
      cv_.notify_all();
    });
    c_.set_message_handler([this](websocketpp::connection_hdl, Client::message_ptr msg) {
      std::lock_guard<std::mutex> l(m_);
      (msg->get_opcode() == websocketpp::frame::opcode::text ? texts_ : binaries_)
          .push_back(msg->get_payload());
      cv_.notify_all();
    });
    websocketpp::lib::error_code ec;
    auto con = c_.get_connection("ws://127.0.0.1:" + std::to_string(port), ec);
    if (!subprotocol.empty()) con->add_subprotocol(subprotocol);
    c_.connect(con);
    thread_ = std::thread([this] { c_.run(); });
  }
  ~TestClient() {
    c_.stop();
    thread_.join();
  }
  bool wait_open() {
    std::unique_lock<std::mutex> l(m_);
    cv_.wait_for(l, std::chrono::seconds(5), [&] { return open_ || failed_; });
    return open_;
  }
  /// Waits for `n` text messages; returns them.
  std::vector<std::string> texts(std::size_t n) {
    std::unique_lock<std::mutex> l(m_);
    cv_.wait_for(l, std::chrono::seconds(5), [&] { return texts_.size() >= n; });
    return texts_;
  }
  std::vector<std::string> binaries(std::size_t n) {
    std::unique_lock<std::mutex> l(m_);
    cv_.wait_for(l, std::chrono::seconds(5), [&] { return binaries_.size() >= n; });
    return binaries_;
  }
  void send(const std::string& text) { c_.send(handle_, text, websocketpp::frame::opcode::text); }

 private:
  Client c_;
  std::thread thread_;
  std::mutex m_;
  std::condition_variable cv_;
  websocketpp::connection_hdl handle_;
  bool open_ = false, failed_ = false;
  std::vector<std::string> texts_, binaries_;
};

}  // namespace hubot::live::testing
