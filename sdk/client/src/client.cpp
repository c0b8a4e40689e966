#include "tseasl/client/client.hpp"

#include "grpc/health/v1/health.grpc.pb.h"

#include <algorithm>
#include <fstream>
#include <random>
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

bool isResumable(const CallStatus& status) {
  switch (status.code) {
    case grpc::StatusCode::OK:                // the server ended the stream normally
    case grpc::StatusCode::INVALID_ARGUMENT:  // a bad hello: it would be refused again
    case grpc::StatusCode::NOT_FOUND:         // an unknown profile
    case grpc::StatusCode::PERMISSION_DENIED:
    case grpc::StatusCode::UNAUTHENTICATED:
    case grpc::StatusCode::FAILED_PRECONDITION:
    case grpc::StatusCode::ABORTED:  // a newer stream of this robot replaced it
    case grpc::StatusCode::UNIMPLEMENTED:
    case grpc::StatusCode::ALREADY_EXISTS:
    case grpc::StatusCode::OUT_OF_RANGE: return false;
    default: return true;  // UNAVAILABLE (gone, draining), INTERNAL (a proxy's reset), ...
  }
}

Session::Session(std::shared_ptr<const std::vector<Endpoint>> endpoints, std::string robot_id,
                 std::string profile, SessionOptions options, std::string authorization)
    : endpoints_(std::move(endpoints)),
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

std::optional<v1::ResumeRecord> Session::resumeRecord() const {
  std::lock_guard lock(mutex_);
  if (!selected_ || !goal_) return std::nullopt;
  v1::ResumeRecord record;
  *record.mutable_trajectory() = *selected_;
  record.set_goal_id(goal_->second);
  record.set_last_cycle(last_cycle_);
  return record;
}

std::uint64_t Session::resumes() const {
  std::lock_guard lock(mutex_);
  return resumes_;
}

std::string Session::address() const {
  std::lock_guard lock(write_mutex_);
  return (*endpoints_)[endpoint_].address;
}

CallStatus Session::open(std::size_t index, std::chrono::milliseconds timeout) {
  shutdownStream();  // the old stream's reader, if any
  v1::ClientMessage hello;
  hello.mutable_hello()->set_robot_id(robot_id_);
  hello.mutable_hello()->set_profile(profile_);
  api::toMessage(options_.motions, *hello.mutable_hello()->mutable_motions());
  if (auto record = resumeRecord()) *hello.mutable_hello()->mutable_resume() = std::move(*record);
  {
    std::lock_guard lock(mutex_);
    inbox_.clear();
    hello_.reset();
    ended_.reset();
    opening_ = true;
    hello.set_sequence(++sequence_);
  }
  {
    std::lock_guard lock(write_mutex_);
    endpoint_ = index;
    context_ = std::make_unique<grpc::ClientContext>();
    if (!authorization_.empty()) context_->AddMetadata("authorization", authorization_);
    // The hello waits for the channel to connect (a server coming back, a replica behind a
    // balancer) instead of failing at once on a cached connection failure; the timeout below
    // bounds that wait. The call's metadata goes out with the hello, from the reader thread.
    context_->set_wait_for_ready(true);
    context_->set_initial_metadata_corked(true);
    stream_ = (*endpoints_)[index].stub->Navigate(context_.get());
    writes_done_ = false;
  }
  reader_ = std::thread([this, hello = std::move(hello)]() mutable { readLoop(std::move(hello)); });
  std::unique_lock lock(mutex_);
  if (!changed_.wait_for(lock, timeout, [this] { return hello_.has_value() || ended_.has_value(); })) {
    lock.unlock();
    shutdownStream();
    return {
        grpc::StatusCode::DEADLINE_EXCEEDED,
        {},
        "no answer to the hello from " + address() + " within " + std::to_string(timeout.count()) + " ms"};
  }
  if (ended_) return *ended_;
  ack_ = *hello_;
  return {};
}

void Session::rememberResultLocked(const v1::ServerMessage& message) {
  if (!message.has_cycle()) return;
  last_cycle_ = std::max(last_cycle_, message.cycle().cycle());
  // A result of a request sent before the current goal was planned for the old one.
  if (message.sequence() < goal_sequence_) return;
  if (message.cycle().selected().points_size() >= 2) {
    selected_ = message.cycle().selected();
  } else {
    selected_.reset();  // no path: the robot has nothing to resume
  }
}

void Session::readLoop(v1::ClientMessage hello) {
  // Written here, not by open(): with wait-for-ready the write waits for the connection, and
  // open() must be free to give up (cancel) at its timeout. No lock: write() refuses while
  // opening_, and open() does not touch the stream until this thread ends or the hello is answered.
  const bool written = stream_->Write(hello);
  v1::ServerMessage message;
  while (written && stream_->Read(&message)) {
    std::lock_guard lock(mutex_);
    if (message.has_hello_ack()) {
      hello_ = message.hello_ack();
      opening_ = false;
    } else {
      rememberResultLocked(message);
      inbox_.push_back(std::move(message));
    }
    changed_.notify_all();
  }
  const grpc::Status status = stream_->Finish();
  std::lock_guard lock(mutex_);
  ended_ = fromGrpc(status);
  opening_ = false;
  changed_.notify_all();
}

CallStatus Session::write(v1::ClientMessage& message, bool more_follow) {
  std::lock_guard lock(write_mutex_);
  {
    std::lock_guard state(mutex_);
    if (ended_) return {grpc::StatusCode::UNAVAILABLE, {}, "the stream has ended: " + ended_->toString()};
    if (opening_)
      return {grpc::StatusCode::UNAVAILABLE, {}, "the stream is opening (its hello is unanswered)"};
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
  const bool same = goal_ && goal_->second == goal_id && goal_->first.x == goal.x &&
                    goal_->first.y == goal.y && goal_->first.yaw == goal.yaw;
  if (!same) {
    // A new goal: the trajectory selected for the old one is nothing to resume.
    selected_.reset();
    goal_sequence_ = m.sequence();
  }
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

CycleOutcome Session::endedOutcome(std::chrono::milliseconds timeout) {
  CycleOutcome out;
  out.status = {grpc::StatusCode::UNAVAILABLE, {}, "the stream has ended"};
  bool closed_by_us = false;
  {
    std::lock_guard write_lock(write_mutex_);  // the lock order of write(): write_mutex_, mutex_
    closed_by_us = writes_done_;
  }
  std::unique_lock lock(mutex_);
  if (!closed_by_us && !changed_.wait_for(lock, std::min(timeout, options_.resume.attempt_timeout),
                                          [this] { return ended_.has_value(); })) {
    // A stream that fails writes and never reports why: broken all the same (open() cancels its
    // reader before the next stream).
    ended_ =
        CallStatus{grpc::StatusCode::UNAVAILABLE,
                   {},
                   "a write failed and the stream reported no status within " +
                       std::to_string(std::min(timeout, options_.resume.attempt_timeout).count()) + " ms"};
  }
  if (ended_) out.status.message += ": " + ended_->toString();
  return out;
}

bool Session::endedResumably() {
  if (!options_.auto_resume) return false;
  const auto end = ended();
  return end && isResumable(*end);
}

CallStatus Session::resumeIfEnded() {
  return endedResumably() ? resume(options_.resume) : CallStatus{};
}

CycleOutcome Session::cycleWith(const MapPatch* patch, const RobotState& state, const CycleOptions& options,
                                std::chrono::milliseconds timeout) {
  // What a reconnect resends, sent or not: the same bookkeeping as sendPatch and sendState.
  const auto remember = [&] {
    std::lock_guard lock(mutex_);
    if (patch != nullptr) rememberPatchLocked(*patch);
    state_ = state;
  };
  for (int attempt = 0;; ++attempt) {
    if (auto st = resumeIfEnded(); !st.ok()) {
      remember();  // for the stream that comes next
      return {st, {}, {}, attempt > 0};
    }
    v1::ClientMessage m;
    fillCycleRequest(options, *m.mutable_cycle());
    if (patch != nullptr) api::toMessage(*patch, *m.mutable_cycle()->mutable_patch());
    api::toMessage(state, *m.mutable_cycle()->mutable_state());
    const CallStatus sent = write(m);
    remember();
    CycleOutcome out = sent.ok() ? waitFor(m.sequence(), timeout) : endedOutcome(timeout);
    out.retried = attempt > 0;
    if (out.ok() || attempt > 0 || !endedResumably()) return out;
    // The stream ended before the answer: once more on the resumed stream, whose map already
    // holds the patch (the resume resends the client's copy).
    patch = nullptr;
  }
}

CycleOutcome Session::cycle(const CycleOptions& options, std::chrono::milliseconds timeout) {
  for (int attempt = 0;; ++attempt) {
    if (auto st = resumeIfEnded(); !st.ok()) return {st, {}, {}, attempt > 0};
    const std::uint64_t seq = requestCycle(options);
    CycleOutcome out = seq == 0 ? endedOutcome(timeout) : waitFor(seq, timeout);
    out.retried = attempt > 0;
    if (out.ok() || attempt > 0 || !endedResumably()) return out;
  }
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
  std::optional<CostMap> map;
  std::optional<RobotState> state;
  std::optional<std::pair<Pose2, std::uint64_t>> goal;
  {
    std::lock_guard lock(mutex_);
    map = map_;
    state = state_;
    goal = goal_;
  }
  // The next address first (the last one failed or told us to move), the failed one last, and
  // channels already known to be failing after those that may answer.
  const std::size_t n = endpoints_->size();
  std::vector<std::size_t> order;
  for (std::size_t k = 1; k <= n; ++k) order.push_back((endpoint_ + k) % n);
  std::stable_partition(order.begin(), order.end(), [&](std::size_t i) {
    return (*endpoints_)[i].channel->GetState(true) != GRPC_CHANNEL_TRANSIENT_FAILURE;
  });
  CallStatus st;
  for (const std::size_t index : order) {
    st = open(index, timeout);
    if (st.ok() || !isResumable(st)) break;
  }
  if (!st.ok()) return st;
  {
    std::lock_guard lock(mutex_);
    ++resumes_;
  }
  if (map) {
    if (auto sent = sendMap(*map); !sent.ok()) return sent;
  }
  if (state) {
    if (auto sent = sendState(*state); !sent.ok()) return sent;
  }
  if (goal) {
    // The same goal again: sendGoal keeps the resume record (nothing changed).
    if (auto sent = sendGoal(goal->first, goal->second); !sent.ok()) return sent;
  }
  return {};
}

CallStatus Session::resume(const ResumePolicy& policy) {
  const auto give_up = std::chrono::steady_clock::now() + policy.give_up_after;
  thread_local std::minstd_rand random(std::random_device{}());
  std::uniform_real_distribution<double> jitter(1.0 - policy.jitter, 1.0 + policy.jitter);
  double backoff_ms = static_cast<double>(policy.initial_backoff.count());
  for (;;) {
    const CallStatus st = reconnect(policy.attempt_timeout);
    if (st.ok() || !isResumable(st)) return st;
    const auto now = std::chrono::steady_clock::now();
    if (now >= give_up) {
      return {
          st.code, st.field,
          "gave up resuming after " + std::to_string(policy.give_up_after.count()) + " ms: " + st.message};
    }
    const auto wait = std::min(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                   std::chrono::duration<double, std::milli>(backoff_ms * jitter(random))),
                               give_up - now);
    std::this_thread::sleep_for(wait);
    backoff_ms = std::min(static_cast<double>(policy.max_backoff.count()), backoff_ms * policy.multiplier);
  }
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

std::vector<std::string> splitAddresses(const std::string& addresses) {
  // A target with a scheme is gRPC's to read (its own lists included).
  for (const char* scheme : {"dns:", "ipv4:", "ipv6:", "unix:", "unix-abstract:", "vsock:"}) {
    if (addresses.rfind(scheme, 0) == 0) return {addresses};
  }
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(addresses);
  while (std::getline(in, item, ',')) {
    const auto first = item.find_first_not_of(" \t");
    const auto last = item.find_last_not_of(" \t");
    if (first != std::string::npos) out.push_back(item.substr(first, last - first + 1));
  }
  if (out.empty())
    throw ClientError({grpc::StatusCode::INVALID_ARGUMENT, "address", "no server address given"});
  return out;
}

namespace {
std::shared_ptr<const std::vector<Endpoint>> makeEndpoints(const std::vector<std::string>& addresses,
                                                           const ChannelOptions& options) {
  auto endpoints = std::make_shared<std::vector<Endpoint>>();
  for (const auto& address : addresses) {
    auto channel = makeChannel(address, options);
    endpoints->push_back({address, channel, v1::Planner::NewStub(channel)});
  }
  if (endpoints->empty())
    throw ClientError({grpc::StatusCode::INVALID_ARGUMENT, "address", "no server address given"});
  return endpoints;
}
}  // namespace

Client::Client(const std::string& address, const ChannelOptions& options)
    : Client(splitAddresses(address), options) {}

Client::Client(const std::vector<std::string>& addresses, const ChannelOptions& options)
    : endpoints_(makeEndpoints(addresses, options)) {
  const std::string token = readToken(options.token_file);
  if (!token.empty()) authorization_ = "Bearer " + token;
}

Client::Client(std::shared_ptr<grpc::Channel> channel, std::string token)
    : endpoints_(std::make_shared<const std::vector<Endpoint>>(
          std::vector<Endpoint>{{"", channel, v1::Planner::NewStub(channel)}})),
      authorization_(token.empty() ? std::string() : "Bearer " + token) {}

std::size_t Client::connectedIndex() const {
  for (std::size_t k = 0; k < endpoints_->size(); ++k) {
    if ((*endpoints_)[k].channel->GetState(false) == GRPC_CHANNEL_READY) return k;
  }
  return 0;
}

const Endpoint& Client::endpoint() const {
  return (*endpoints_)[connectedIndex()];
}

void Client::authorize(grpc::ClientContext& context) const {
  if (!authorization_.empty()) context.AddMetadata("authorization", authorization_);
}

CallStatus Client::tryNavigate(const std::string& robot_id, const std::string& profile,
                               std::unique_ptr<Session>& session, const SessionOptions& options,
                               std::chrono::milliseconds timeout) {
  session.reset(new Session(endpoints_, robot_id, profile, options, authorization_));
  // The first session starts on a connected address when there is one.
  auto st = session->open(connectedIndex(), timeout);
  if (!st.ok() && endpoints_->size() > 1 && isResumable(st)) {
    // Another address may answer: one round over the rest, as a resume would.
    st = session->reconnect(timeout);
    if (st.ok()) session->resumes_ = 0;
  }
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
  return fromGrpc(endpoint().stub->Plan(&ctx, request, &response));
}

CallStatus Client::listProfiles(v1::ListProfilesResponse& response, std::chrono::milliseconds timeout) {
  grpc::ClientContext ctx;
  ctx.set_deadline(after(timeout));
  authorize(ctx);
  return fromGrpc(endpoint().stub->ListProfiles(&ctx, v1::ListProfilesRequest{}, &response));
}

CallStatus Client::health(bool& serving, std::chrono::milliseconds timeout) {
  auto stub = grpc::health::v1::Health::NewStub(endpoint().channel);
  grpc::ClientContext ctx;
  ctx.set_deadline(after(timeout));
  grpc::health::v1::HealthCheckResponse response;
  const auto st = stub->Check(&ctx, grpc::health::v1::HealthCheckRequest{}, &response);
  serving = st.ok() && response.status() == grpc::health::v1::HealthCheckResponse::SERVING;
  return fromGrpc(st);
}

bool Client::waitForConnected(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    for (const auto& e : *endpoints_) {
      if (e.channel->GetState(true) == GRPC_CHANNEL_READY) return true;
    }
    if (std::chrono::steady_clock::now() >= deadline) return false;
    if (endpoints_->size() == 1) return endpoints_->front().channel->WaitForConnected(after(timeout));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace tseasl::client
