#include "tseasl/client/client.hpp"

#include "grpc/health/v1/health.grpc.pb.h"

#include <fstream>
#include <sstream>

namespace tseasl::client {

namespace {

CallStatus fromGrpc(const grpc::Status& s) {
  return {s.error_code(), {}, s.error_message()};
}

std::chrono::system_clock::time_point after(std::chrono::milliseconds timeout) {
  return std::chrono::system_clock::now() + timeout;
}

}  // namespace

std::string CallStatus::toString() const {
  std::string s = api::codeName(code);
  if (!message.empty()) s += ": " + message;
  return s;
}

// ---- Session ----------------------------------------------------------------------------------

Session::Session(std::shared_ptr<v1::Planner::Stub> stub, std::string robot_id, std::string profile,
                 SessionOptions options, std::string authorization)
    : stub_(std::move(stub)),
      authorization_(std::move(authorization)),
      robot_id_(std::move(robot_id)),
      profile_(std::move(profile)),
      options_(std::move(options)) {}

Session::~Session() {
  shutdownStream();
}

void Session::shutdownStream() {
  {
    std::lock_guard lock(write_mutex_);
    if (context_) context_->TryCancel();
  }
  if (reader_.joinable()) reader_.join();
}

CallStatus Session::open(std::chrono::milliseconds timeout) {
  {
    std::lock_guard lock(mutex_);
    inbox_.clear();
    hello_.reset();
    ended_.reset();
  }
  {
    std::lock_guard lock(write_mutex_);
    context_ = std::make_unique<grpc::ClientContext>();
    if (!authorization_.empty()) context_->AddMetadata("authorization", authorization_);
    stream_ = stub_->Navigate(context_.get());
    writes_done_ = false;
  }
  reader_ = std::thread([this] { readLoop(); });
  v1::ClientMessage hello;
  hello.mutable_hello()->set_robot_id(robot_id_);
  hello.mutable_hello()->set_profile(profile_);
  api::toMessage(options_.motions, *hello.mutable_hello()->mutable_motions());
  if (auto st = write(hello); !st.ok()) {
    // The reason is the stream's status, which the reader collects.
    if (auto end = waitEnded(timeout)) return *end;
    return st;
  }
  std::unique_lock lock(mutex_);
  if (!changed_.wait_for(lock, timeout, [this] { return hello_.has_value() || ended_.has_value(); })) {
    return {grpc::StatusCode::DEADLINE_EXCEEDED, {}, "no answer to the hello within the timeout"};
  }
  if (ended_) return *ended_;
  ack_ = *hello_;
  return {};
}

void Session::readLoop() {
  v1::ServerMessage message;
  while (stream_->Read(&message)) {
    std::lock_guard lock(mutex_);
    if (message.has_hello_ack()) {
      hello_ = message.hello_ack();
    } else {
      inbox_.push_back(std::move(message));
    }
    changed_.notify_all();
  }
  const grpc::Status status = stream_->Finish();
  std::lock_guard lock(mutex_);
  ended_ = fromGrpc(status);
  changed_.notify_all();
}

CallStatus Session::write(v1::ClientMessage& message, bool more_follow) {
  std::lock_guard lock(write_mutex_);
  {
    std::lock_guard state(mutex_);
    if (ended_) return {grpc::StatusCode::UNAVAILABLE, {}, "the stream has ended: " + ended_->toString()};
    message.set_sequence(++sequence_);
  }
  grpc::WriteOptions options;
  if (more_follow) options.set_buffer_hint();  // sent with the next message, in one flush
  if (writes_done_ || !stream_->Write(message, options)) {
    return {grpc::StatusCode::UNAVAILABLE, {}, "the stream is closed"};
  }
  return {};
}

CallStatus Session::sendMap(const CostMap& map) {
  v1::ClientMessage m;
  api::toMessage(map, *m.mutable_map());
  auto st = write(m);
  std::lock_guard lock(mutex_);
  map_ = map;
  return st;
}

void Session::rememberPatchLocked(const MapPatch& patch) {
  if (!map_) return;
  try {
    map_->applyPatch(patch);
  } catch (const std::exception&) {
    // The server reports the bad patch; the client's copy stays as the server's does.
  }
}

CallStatus Session::sendPatch(const MapPatch& patch, bool more_follow) {
  v1::ClientMessage m;
  api::toMessage(patch, *m.mutable_patch());
  auto st = write(m, more_follow);
  std::lock_guard lock(mutex_);
  rememberPatchLocked(patch);
  return st;
}

CallStatus Session::sendState(const RobotState& state, bool more_follow) {
  v1::ClientMessage m;
  api::toMessage(state, *m.mutable_state());
  auto st = write(m, more_follow);
  std::lock_guard lock(mutex_);
  state_ = state;
  return st;
}

CallStatus Session::sendGoal(const Pose2& goal, std::uint64_t goal_id) {
  v1::ClientMessage m;
  api::toMessage(goal, *m.mutable_goal()->mutable_pose());
  m.mutable_goal()->set_goal_id(goal_id);
  auto st = write(m);
  std::lock_guard lock(mutex_);
  goal_ = {goal, goal_id};
  return st;
}

std::uint64_t Session::sendRaw(v1::ClientMessage message) {
  if (!write(message).ok()) return 0;
  return message.sequence();
}

void Session::fillCycleRequest(const CycleOptions& options, v1::CycleRequest& request) {
  request.set_deadline_ms(options.deadline_ms);
  request.set_max_expansions(options.max_expansions);
  request.set_record_search_sets(options.record_search_sets);
}

std::uint64_t Session::requestCycle(const CycleOptions& options) {
  v1::ClientMessage m;
  fillCycleRequest(options, *m.mutable_cycle());
  if (!write(m).ok()) return 0;
  return m.sequence();
}

CycleOutcome Session::endedOutcome() {
  CycleOutcome out;
  out.status = {grpc::StatusCode::UNAVAILABLE, {}, "the stream has ended"};
  if (auto end = ended()) out.status.message += ": " + end->toString();
  return out;
}

CycleOutcome Session::cycleWith(const MapPatch* patch, const RobotState& state, const CycleOptions& options,
                                std::chrono::milliseconds timeout) {
  v1::ClientMessage m;
  fillCycleRequest(options, *m.mutable_cycle());
  if (patch != nullptr) api::toMessage(*patch, *m.mutable_cycle()->mutable_patch());
  api::toMessage(state, *m.mutable_cycle()->mutable_state());
  const CallStatus sent = write(m);
  {
    // What a reconnect resends: the same bookkeeping as sendPatch and sendState.
    std::lock_guard lock(mutex_);
    if (patch != nullptr) rememberPatchLocked(*patch);
    state_ = state;
  }
  if (!sent.ok()) return endedOutcome();
  return waitFor(m.sequence(), timeout);
}

CycleOutcome Session::cycle(const CycleOptions& options, std::chrono::milliseconds timeout) {
  const std::uint64_t seq = requestCycle(options);
  if (seq == 0) return endedOutcome();
  return waitFor(seq, timeout);
}

std::optional<v1::ServerMessage> Session::next(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout, [this] { return !inbox_.empty() || ended_.has_value(); });
  if (inbox_.empty()) return std::nullopt;
  v1::ServerMessage m = std::move(inbox_.front());
  inbox_.pop_front();
  return m;
}

CycleOutcome Session::waitFor(std::uint64_t sequence, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  CycleOutcome out;
  std::unique_lock lock(mutex_);
  for (;;) {
    while (!inbox_.empty()) {
      v1::ServerMessage m = std::move(inbox_.front());
      inbox_.pop_front();
      if (m.has_cycle() && m.sequence() >= sequence) {
        out.result = std::move(*m.mutable_cycle());
        return out;
      }
      if (m.has_error()) {
        CallStatus error{static_cast<grpc::StatusCode>(m.error().code()), m.error().field(),
                         m.error().message()};
        if (m.sequence() == sequence) {
          out.status = std::move(error);
          return out;
        }
        // About another message the caller sent: reported with this outcome, not dropped.
        out.message_errors.push_back({m.sequence(), std::move(error)});
      }
      // An older cycle's result: not what the caller waits for.
    }
    if (ended_) {
      out.status = {grpc::StatusCode::UNAVAILABLE, {}, "the stream ended: " + ended_->toString()};
      return out;
    }
    if (changed_.wait_until(lock, deadline) == std::cv_status::timeout && inbox_.empty() && !ended_) {
      out.status = {grpc::StatusCode::DEADLINE_EXCEEDED, {}, "no cycle result within the timeout"};
      return out;
    }
  }
}

std::optional<CallStatus> Session::ended() {
  std::lock_guard lock(mutex_);
  return ended_;
}

std::optional<CallStatus> Session::waitEnded(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout, [this] { return ended_.has_value(); });
  return ended_;
}

CallStatus Session::reconnect(std::chrono::milliseconds timeout) {
  shutdownStream();
  std::optional<CostMap> map;
  std::optional<RobotState> state;
  std::optional<std::pair<Pose2, std::uint64_t>> goal;
  {
    std::lock_guard lock(mutex_);
    map = map_;
    state = state_;
    goal = goal_;
  }
  if (auto st = open(timeout); !st.ok()) return st;
  if (map) {
    if (auto st = sendMap(*map); !st.ok()) return st;
  }
  if (state) {
    if (auto st = sendState(*state); !st.ok()) return st;
  }
  if (goal) {
    if (auto st = sendGoal(goal->first, goal->second); !st.ok()) return st;
  }
  return {};
}

CallStatus Session::close() {
  {
    std::lock_guard lock(write_mutex_);
    if (stream_ && !writes_done_) {
      writes_done_ = true;
      stream_->WritesDone();
    }
  }
  if (reader_.joinable()) reader_.join();
  std::lock_guard lock(mutex_);
  return ended_.value_or(CallStatus{});
}

// ---- Client -----------------------------------------------------------------------------------

namespace {

std::string readClientFile(const std::string& file, const std::string& what) {
  std::ifstream in(file);
  if (!in)
    throw ClientError({grpc::StatusCode::INVALID_ARGUMENT, what, "cannot read " + what + " '" + file + "'"});
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The token in a token file: its content without surrounding whitespace (a trailing newline).
std::string readToken(const std::string& file) {
  if (file.empty()) return {};
  std::string token = readClientFile(file, "token file");
  const auto first = token.find_first_not_of(" \t\r\n");
  const auto last = token.find_last_not_of(" \t\r\n");
  token = first == std::string::npos ? std::string() : token.substr(first, last - first + 1);
  if (token.empty()) {
    throw ClientError(
        {grpc::StatusCode::INVALID_ARGUMENT, "token file", "token file '" + file + "' is empty"});
  }
  return token;
}

}  // namespace

std::shared_ptr<grpc::Channel> makeChannel(const std::string& address, const ChannelOptions& options) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 * 1024 * 1024);
  // Reconnect quickly after a server restart.
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 100);
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 2000);
  if (!options.secure()) {
    if (!options.server_name.empty()) {
      throw ClientError({grpc::StatusCode::INVALID_ARGUMENT, "server name",
                         "a server name override needs TLS (a CA file, a client certificate or --tls)"});
    }
    return grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args);
  }
  if (options.cert_file.empty() != options.key_file.empty()) {
    throw ClientError({grpc::StatusCode::INVALID_ARGUMENT, "client certificate",
                       "a client certificate and its key go together"});
  }
  grpc::SslCredentialsOptions ssl;
  if (!options.ca_file.empty()) ssl.pem_root_certs = readClientFile(options.ca_file, "CA file");
  if (!options.cert_file.empty()) {
    ssl.pem_cert_chain = readClientFile(options.cert_file, "client certificate");
    ssl.pem_private_key = readClientFile(options.key_file, "client key");
  }
  if (!options.server_name.empty()) args.SetSslTargetNameOverride(options.server_name);
  return grpc::CreateCustomChannel(address, grpc::SslCredentials(ssl), args);
}

Client::Client(const std::string& address, const ChannelOptions& options)
    : Client(makeChannel(address, options), readToken(options.token_file)) {}

Client::Client(std::shared_ptr<grpc::Channel> channel, std::string token)
    : channel_(std::move(channel)),
      stub_(v1::Planner::NewStub(channel_)),
      authorization_(token.empty() ? std::string() : "Bearer " + token) {}

void Client::authorize(grpc::ClientContext& context) const {
  if (!authorization_.empty()) context.AddMetadata("authorization", authorization_);
}

CallStatus Client::tryNavigate(const std::string& robot_id, const std::string& profile,
                               std::unique_ptr<Session>& session, const SessionOptions& options,
                               std::chrono::milliseconds timeout) {
  session.reset(new Session(stub_, robot_id, profile, options, authorization_));
  auto st = session->open(timeout);
  if (!st.ok()) session.reset();
  return st;
}

std::unique_ptr<Session> Client::navigate(const std::string& robot_id, const std::string& profile,
                                          const SessionOptions& options, std::chrono::milliseconds timeout) {
  std::unique_ptr<Session> session;
  if (auto st = tryNavigate(robot_id, profile, session, options, timeout); !st.ok()) throw ClientError(st);
  return session;
}

CallStatus Client::plan(const v1::PlanRequest& request, v1::PlanResponse& response,
                        std::chrono::milliseconds timeout) {
  grpc::ClientContext ctx;
  ctx.set_deadline(after(timeout));
  authorize(ctx);
  return fromGrpc(stub_->Plan(&ctx, request, &response));
}

CallStatus Client::listProfiles(v1::ListProfilesResponse& response, std::chrono::milliseconds timeout) {
  grpc::ClientContext ctx;
  ctx.set_deadline(after(timeout));
  authorize(ctx);
  return fromGrpc(stub_->ListProfiles(&ctx, v1::ListProfilesRequest{}, &response));
}

CallStatus Client::health(bool& serving, std::chrono::milliseconds timeout) {
  auto stub = grpc::health::v1::Health::NewStub(channel_);
  grpc::ClientContext ctx;
  ctx.set_deadline(after(timeout));
  grpc::health::v1::HealthCheckResponse response;
  const auto st = stub->Check(&ctx, grpc::health::v1::HealthCheckRequest{}, &response);
  serving = st.ok() && response.status() == grpc::health::v1::HealthCheckResponse::SERVING;
  return fromGrpc(st);
}

bool Client::waitForConnected(std::chrono::milliseconds timeout) {
  return channel_->WaitForConnected(after(timeout));
}

}  // namespace tseasl::client
