#pragma once
// A stand-in for the player's Director, for the socket tests: a fixed gloss table, every sign the
// same duration; serve() answers the server's queued requests as the player's frame loop does, and a
// frame-loop step (advance) publishes sign-start, sign-end and utterance-done through the real
// Server at the times a player would.

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "signcom/core/error.h"
#include "signcom/ipc/protocol.h"
#include "signcom/ipc/server.h"

namespace signcom::ipc::test {

class StandInPlanner {
 public:
  // Glosses MOI (3 instances), DEMANDER (2), AMI (4), BONJOUR (1); the letters A..Z (1 each) for
  // fingerspelling. Each sign lasts sign_ns (scaled by 1 / speed, times repeat).
  explicit StandInPlanner(std::int64_t sign_ns = 50'000'000);

  // The server to publish events through; the planner publishes nothing until it is set.
  void attach(Server* server) { server_ = server; }

  Result<PlanSummary> say(const SayRequest& request);
  Result<PlanSummary> replace(UtteranceId utterance, const SayRequest& request);
  Result<std::vector<UtteranceId>> cancel(std::optional<UtteranceId> utterance);
  Result<std::vector<GlossCount>> list_glosses();
  Result<PropertyValue> get_property(Property property);
  Result<void> set_property(Property property, const PropertyValue& value);

  // Answers every request queued in the server (say, replace, cancel, list_glosses, get, set, and
  // stats with an empty player object); replies, then the accepted event, then the events a request
  // raised.
  void serve(Server& server);

  // One frame at time now_ns: publishes the events due (shown_ns = now_ns).
  void advance(std::int64_t now_ns);
  bool idle() const { return queue_.empty(); }

  std::vector<SayRequest> requests;  // every say / replace request received, for assertions

 private:
  struct Utterance {
    PlanSummary plan;
    std::int64_t received_ns = 0;
    std::int64_t start_ns = -1;  // when its first sign started; -1: pending
    std::size_t next = 0;        // the sign to start or end next
    bool in_sign = false;
  };
  Result<PlanSummary> plan(const SayRequest& request);
  void finish(Utterance& u, DoneReason reason, std::int64_t now_ns);

  std::map<std::string, std::uint32_t, std::less<>> glosses_;
  std::int64_t sign_ns_;
  UtteranceId next_id_ = 1;
  std::deque<Utterance> queue_;
  Server* server_ = nullptr;
  double speed_ = 1.0;
  std::string camera_ = "front";
  bool idle_ = true;
  PropertyValue gaze_ = true;
};

}  // namespace signcom::ipc::test
