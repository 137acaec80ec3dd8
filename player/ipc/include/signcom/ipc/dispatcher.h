#pragma once
// What the socket server asks of the player. The lead's planner implements it; tests use a stand-in.
// The server calls every method on the thread that calls Server::poll() (the frame thread), one at a
// time, so an implementation needs no locking against the server. Each method must return quickly
// (it runs inside the frame loop): plan, do not wait for anything. Errors are for the client: the
// message is sent back verbatim and should name what was wrong ("unknown gloss 'FOO' (glosses[2])").

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "signcom/core/error.h"
#include "signcom/ipc/protocol.h"

namespace signcom::ipc {

class Dispatcher {
 public:
  virtual ~Dispatcher() = default;

  // Plans an utterance and queues it (or interrupts what plays, per request.priority). The server
  // replies with the plan and publishes the `accepted` event itself; the player publishes the later
  // events (sign-start, sign-end, utterance-done) with the returned utterance id.
  virtual Result<PlanSummary> say(const SayRequest& request) = 0;

  // Replaces a pending or playing utterance by a new one (a clean blend-out if it plays). The old one
  // ends with utterance-done reason "replaced". not_found when `utterance` is neither pending nor
  // playing.
  virtual Result<PlanSummary> replace(UtteranceId utterance, const SayRequest& request) = 0;

  // Cancels one utterance, or all pending and playing ones when `utterance` is empty. Returns the ids
  // cancelled (each ends with utterance-done reason "cancelled"). not_found for an unknown id.
  virtual Result<std::vector<UtteranceId>> cancel(std::optional<UtteranceId> utterance) = 0;

  // Every gloss of the corpus with its number of recorded instances, sorted by gloss.
  virtual Result<std::vector<GlossCount>> list_glosses() = 0;

  // Property values carry the type of their property (protocol.h): the server checks types and
  // ranges before set_property() is called.
  virtual Result<PropertyValue> get_property(Property property) = 0;
  virtual Result<void> set_property(Property property, const PropertyValue& value) = 0;

  // The `stats` command's "player" member: a JSON object (text) of the implementation's own
  // figures (the player: its frame times since the last reset). `reset` starts a new window after
  // these figures are taken. Default: an empty object.
  virtual Result<std::string> stats(bool reset) {
    (void)reset;
    return std::string("{}");
  }
};

}  // namespace signcom::ipc
