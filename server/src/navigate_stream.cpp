#include "navigate_stream.hpp"

#include "tseasl/core/error.hpp"

#include <spdlog/spdlog.h>

#include <chrono>

namespace tseasl::server {

namespace {

bool validRobotId(const std::string& id) {
  if (id.empty() || id.size() > 128) return false;
  for (const char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}

SteadyClock::time_point rpcDeadline(const grpc::CallbackServerContext* context) {
  const auto d = context->deadline();
  if (d == std::chrono::system_clock::time_point::max()) return SteadyClock::time_point::max();
  const auto remaining = d - std::chrono::system_clock::now();
  return SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(remaining);
}

}  // namespace

NavigateStream* NavigateStream::start(PlannerService& service, grpc::CallbackServerContext* context) {
  auto stream = std::shared_ptr<NavigateStream>(new NavigateStream(service, context));
  stream->self_ = stream;
  if (auto st = service.authenticateCall(*context, Method::kNavigate, stream->caller_); !st.ok()) {
    std::lock_guard lock(stream->mutex_);
    stream->finishLocked(st);
    return stream.get();
  }
  stream->StartRead(&stream->incoming_);
  return stream.get();
}

NavigateStream::NavigateStream(PlannerService& service, grpc::CallbackServerContext* context)
    : service_(service), context_(context) {}

std::string NavigateStream::tag() const {
  return robot_id_.empty() ? std::string("[?]") : "[" + robot_id_ + "]";
}

void NavigateStream::OnReadDone(bool ok) {
  if (!ok) {
    std::lock_guard lock(mutex_);
    read_closed_ = true;
    if (!cycle_running_) finishLocked(grpc::Status::OK);
    return;
  }
  bool needs_hello = false;
  {
    std::lock_guard lock(mutex_);
    needs_hello = !session_;
  }
  if (needs_hello) {
    handleHello(incoming_);
  } else {
    std::lock_guard lock(mutex_);
    if (finish_) return;
    if (auto r = service_.limiter().admit(limit_key_, incoming_.ByteSizeLong()); r.refused()) {
      finishLocked(service_.limitRefused(r));
      return;
    }
    const std::uint64_t seq = incoming_.sequence();
    if (incoming_.has_cycle()) {
      if (auto err = session_->inputs.applyCycleInputs(incoming_.cycle())) {
        sendErrorLocked(seq, *err);
      } else {
        handleCycleLocked(incoming_.cycle(), seq);
      }
    } else if (auto err = session_->inputs.apply(incoming_)) {
      sendErrorLocked(seq, *err);
    }
  }
  std::lock_guard lock(mutex_);
  readNextLocked();
}

void NavigateStream::readNextLocked() {
  if (finish_) return;
  // A client that writes but does not read would pile its answers up here: stop reading until
  // it has read enough of them (OnWriteDone reads on). Its further messages wait in gRPC's flow
  // control, within the transport's window.
  if (outgoing_.size() >= kMaxOutgoing) {
    read_paused_ = true;
    return;
  }
  read_paused_ = false;
  StartRead(&incoming_);
}

void NavigateStream::handleHello(const v1::ClientMessage& message) {
  const auto refuse = [this](grpc::StatusCode code, const std::string& text) {
    spdlog::warn("{} session refused: {}", tag(), text);
    service_.metrics().error(codeName(code));
    std::lock_guard lock(mutex_);
    finishLocked(grpc::Status(code, text));
  };
  if (!message.has_hello()) {
    refuse(grpc::StatusCode::INVALID_ARGUMENT,
           "hello: the first message of a Navigate stream must be a hello");
    return;
  }
  const std::string robot_id = message.hello().robot_id();
  if (!validRobotId(robot_id)) {
    refuse(grpc::StatusCode::INVALID_ARGUMENT,
           "hello.robot_id: '" + robot_id.substr(0, 64) + "' must be 1-128 characters of A-Z a-z 0-9 _ . -");
    return;
  }
  if (auto st = service_.authorizeCall(caller_, Method::kNavigate, robot_id); !st.ok()) {
    std::lock_guard lock(mutex_);
    finishLocked(st);
    return;
  }
  const std::string profile_name = message.hello().profile().empty() ? "default" : message.hello().profile();
  const host::ResolvedProfile* profile = service_.registry().profile(profile_name);
  if (profile == nullptr) {
    std::string known;
    for (const auto& [name, p] : service_.registry().profiles()) known += (known.empty() ? "" : ", ") + name;
    refuse(grpc::StatusCode::NOT_FOUND,
           "hello.profile: unknown profile '" + profile_name + "' (known: " + known + ")");
    return;
  }
  std::unique_ptr<Session> session;
  try {
    api::MapLimits limits;
    limits.max_cells = service_.options().max_map_cells;
    session = std::make_unique<Session>(*profile, limits, api::fromMessage(message.hello().motions()));
  } catch (const std::exception& e) {
    refuse(grpc::StatusCode::INTERNAL,
           std::string("hello: cannot create the session's plugin contexts: ") + e.what());
    return;
  }
  // A malformed resume record is answered after the ack; the session opens without it.
  std::optional<MessageError> resume_error;
  if (message.hello().has_resume()) resume_error = session->inputs.setResume(message.hello().resume());
  const std::string limit_key = caller_.identity.empty() ? "robot " + robot_id : caller_.identity;
  if (auto r = service_.limiter().openStream(limit_key); r.refused()) {
    const grpc::Status st = service_.limitRefused(r);
    std::lock_guard lock(mutex_);
    finishLocked(st);
    return;
  }
  {
    std::lock_guard lock(mutex_);
    robot_id_ = robot_id;
    limit_key_ = limit_key;
  }
  PlannerService::Claim claim = service_.claimRobot(robot_id, shared_from_this());
  if (!claim.status.ok()) {
    refuse(claim.status.error_code(), claim.status.error_message());
    return;
  }
  if (claim.replaced) claim.replaced->endReplaced();
  service_.metrics().sessionOpened();
  const std::uint64_t session_id = service_.nextSessionId();
  const bool resuming = session->inputs.resumePending();
  spdlog::info("[{}] session {} opened with profile '{}' ({} + {}, robot {}){}{}", robot_id, session_id,
               profile_name, profile->search_space_id, profile->arbiter_id, profile->robot_id,
               claim.replaced ? ", replacing the older stream" : "",
               resuming ? ", resuming after cycle " + std::to_string(session->inputs.cycles()) : "");
  std::lock_guard lock(mutex_);
  session_ = std::move(session);
  hello_sequence_ = message.sequence();
  v1::ServerMessage ack;
  auto* a = ack.mutable_hello_ack();
  a->set_session_id(std::to_string(session_id));
  a->set_profile(profile_name);
  a->set_search_space(profile->search_space_id);
  a->set_arbiter(profile->arbiter_id);
  a->set_robot(profile->robot_id);
  a->set_replaced_previous(claim.replaced != nullptr);
  api::toMessage(session_->inputs.motions(), *a->mutable_motions());
  a->set_server_id(service_.replicaId());
  a->set_resume_accepted(resuming);
  enqueueLocked(std::move(ack));
  if (resume_error) {
    spdlog::warn("[{}] resume record refused: {}: {}", robot_id, resume_error->field, resume_error->message);
    sendErrorLocked(hello_sequence_, *resume_error);
  }
  if (draining_) finishLocked(drainStatus());
}

void NavigateStream::handleCycleLocked(const v1::CycleRequest& request, std::uint64_t sequence) {
  if (cycle_running_) {
    const std::uint32_t coalesced = pending_ ? pending_->coalesced + 1 : 0;
    pending_ = Pending{request, sequence, coalesced};
    return;
  }
  startCycleLocked(request, sequence, 0);
}

void NavigateStream::startCycleLocked(const v1::CycleRequest& request, std::uint64_t sequence,
                                      std::uint32_t coalesced) {
  auto prepared = session_->inputs.prepareCycle(request, sequence, rpcDeadline(context_));
  if (auto* err = std::get_if<MessageError>(&prepared)) {
    sendErrorLocked(sequence, *err);
    if (read_closed_) finishLocked(grpc::Status::OK);
    return;
  }
  if (const auto& dropped = std::get<CycleJob>(prepared).resume_dropped) {
    spdlog::info("{} resume record not used: {}: {}", tag(), dropped->field, dropped->message);
    sendErrorLocked(hello_sequence_, *dropped);
  }
  cycle_running_ = true;
  // By when this cycle needs a thread to plan anything before its deadline.
  const SteadyClock::time_point deadline = std::get<CycleJob>(prepared).deadline;
  const double margin_ms = service_.options().yield_margin_ms;
  auto needs_thread_by = SteadyClock::time_point::max();
  if (margin_ms > 0.0 && deadline != SteadyClock::time_point::max()) {
    needs_thread_by = deadline - std::chrono::duration_cast<SteadyClock::duration>(
                                     std::chrono::duration<double, std::milli>(margin_ms));
  }
  service_.pool().post([self = shared_from_this(), job = std::get<CycleJob>(std::move(prepared)),
                        coalesced] { self->runCycle(job, coalesced); },
                       needs_thread_by);
}

void NavigateStream::runCycle(const CycleJob& job, std::uint32_t coalesced) {
  v1::ServerMessage message;
  message.set_sequence(job.sequence);
  std::string route;
  std::string resume_note;
  const auto grace = std::chrono::duration<double, std::milli>(service_.options().deadline_grace_ms);
  // The planner is this worker's alone (cycle_running_ keeps other workers out, the reactor never
  // touches it); session_ itself was set at the hello, before any cycle.
  std::optional<MessageError> err = session_->planner.run(job, cancel_, grace, *message.mutable_cycle(),
                                                          route, resume_note, &service_.pool().yieldAt());
  const double latency_ms =
      std::chrono::duration<double, std::milli>(SteadyClock::now() - job.requested).count();

  std::lock_guard lock(mutex_);
  cycle_running_ = false;
  if (!resume_note.empty()) {
    sendErrorLocked(hello_sequence_, {grpc::StatusCode::UNIMPLEMENTED, "hello.resume",
                                      resume_note + ": a first cycle instead"});
  }
  if (err) {
    spdlog::warn("[{} #{}] cycle failed: {} {}", robot_id_, job.input.cycle, codeName(err->code),
                 err->message);
    sendErrorLocked(job.sequence, *err);
  } else {
    const auto& c = message.cycle();
    spdlog::debug("[{} #{}] {} now {:.2f} s prev' {:.2f} s mhd {:.3f} m plan {:.1f} ms", robot_id_, c.cycle(),
                  route, c.decision().cost_now(), c.decision().cost_prev_updated(), c.decision().mhd(),
                  c.decision().plan_ms());
    service_.metrics().cycleDone(latency_ms, route);
    service_.metrics().heuristicSearch(c.search().heuristic_search());
    const auto bytes = static_cast<double>(c.search().context_bytes());
    service_.metrics().sessionBytes(bytes - context_bytes_);
    context_bytes_ = bytes;
    if (const auto& code = c.decision().repair_error_code(); !code.empty()) {
      service_.metrics().repairFailed(code);
      // A search space without a repair says so every cycle: worth a count, not a warning each time.
      if (code == "UNIMPLEMENTED") {
        spdlog::debug("[{} #{}] no repair: {}", robot_id_, c.cycle(), c.decision().repair_error());
      } else {
        spdlog::warn("[{} #{}] repair failed: {} {}", robot_id_, c.cycle(), code,
                     c.decision().repair_error());
      }
    }
    message.mutable_cycle()->set_coalesced(coalesced);
    enqueueLocked(std::move(message));
  }
  if (draining_) {
    finishLocked(drainStatus());
  } else if (pending_ && !finish_) {
    Pending next = std::move(*pending_);
    pending_.reset();
    startCycleLocked(next.request, next.sequence, next.coalesced);
  } else if (read_closed_) {
    finishLocked(grpc::Status::OK);
  }
}

void NavigateStream::sendErrorLocked(std::uint64_t sequence, const MessageError& error) {
  service_.metrics().error(codeName(error.code));
  spdlog::debug("{} {} {}: {}", tag(), codeName(error.code), error.field, error.message);
  v1::ServerMessage message;
  message.set_sequence(sequence);
  auto* e = message.mutable_error();
  e->set_code(static_cast<int>(error.code));
  e->set_field(error.field);
  e->set_message(error.message);
  enqueueLocked(std::move(message));
}

void NavigateStream::enqueueLocked(v1::ServerMessage message) {
  if (finish_) return;
  outgoing_.push_back(std::move(message));
  if (!writing_) {
    writing_ = true;
    StartWrite(&outgoing_.front());
  }
}

void NavigateStream::OnWriteDone(bool ok) {
  std::lock_guard lock(mutex_);
  outgoing_.pop_front();
  if (!ok) outgoing_.clear();  // the stream is broken; OnDone follows
  if (ok && read_paused_ && outgoing_.size() < kMaxOutgoing) readNextLocked();
  if (!outgoing_.empty()) {
    StartWrite(&outgoing_.front());
    return;
  }
  writing_ = false;
  if (finish_ && !finish_sent_) {
    finish_sent_ = true;
    Finish(*finish_);
  }
}

void NavigateStream::finishLocked(const grpc::Status& status) {
  if (finish_) return;
  finish_ = status;
  pending_.reset();
  if (!writing_) {
    finish_sent_ = true;
    Finish(status);
  }
}

void NavigateStream::endReplaced() {
  cancel_ = true;
  std::lock_guard lock(mutex_);
  spdlog::info("{} older stream replaced by a new hello", tag());
  finishLocked(
      grpc::Status(grpc::StatusCode::ABORTED,
                   "replaced: a newer Navigate stream opened a session for robot '" + robot_id_ + "'"));
}

void NavigateStream::drain() {
  std::lock_guard lock(mutex_);
  draining_ = true;
  if (!cycle_running_) finishLocked(drainStatus());
}

void NavigateStream::OnCancel() {
  cancel_ = true;
}

void NavigateStream::OnDone() {
  std::string robot;
  bool had_session = false;
  std::uint64_t cycles = 0;
  {
    std::lock_guard lock(mutex_);
    if (!limit_key_.empty()) service_.limiter().closeStream(limit_key_);
    robot = robot_id_;
    had_session = session_ != nullptr;
    if (session_) cycles = session_->inputs.cycles();
    service_.metrics().sessionBytes(-context_bytes_);
    context_bytes_ = 0;
  }
  cancel_ = true;
  service_.streamDone(this, robot);
  if (had_session) {
    service_.metrics().sessionClosed();
    spdlog::info("[{}] session closed after {} cycles", robot, cycles);
  }
  std::shared_ptr<NavigateStream> keep = std::move(self_);
  // `keep` goes out of scope here; a cycle still on the pool holds its own reference.
}

}  // namespace tseasl::server
