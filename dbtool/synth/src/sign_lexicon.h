#pragma once
// The sign description file (assets/synth/signs.toml, format in docs/corpus.md) in memory.

#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "signcom/core/error.h"

namespace signcom::synth {

// Finger flexions for [thumb, index, middle, ring, pinky], 0 straight, 1 fully bent.
struct Handshape {
  std::array<float, 5> base{};
  std::array<float, 5> curl{};
  float spread = 0.0f;
  float thumb = 0.0f;  // opposition
};

enum class SignHands { one, symmetric, alternating, dominant_weak };
enum class SignMovement { hold, point, straight, arc, circle, repeated, zigzag, wiggle, twist };

// One expression: (blendshape index, weight) pairs.
using Expression = std::vector<std::pair<int, float>>;

struct SignDescription {
  std::string gloss;
  std::string gram_class;
  SignHands hands = SignHands::one;
  std::string handshape_start, handshape_end;  // names (end == start when no change)
  std::string location_start, location_end;
  glm::vec3 start{0.0f}, end{0.0f};  // resolved locations, right hand, body frame (cm)
  bool has_end_location = false;
  SignMovement movement = SignMovement::hold;
  glm::vec3 direction{0.0f, 0.0f, 1.0f};  // unit, right-hand frame
  float size = 0.0f;                      // cm
  int repeat = 1;
  std::string plane = "front";  // circle plane: front | horizontal | side
  std::string palm_name, fingers_name;
  glm::vec3 palm{0.0f, -1.0f, 0.0f}, fingers{0.0f, 0.0f, 1.0f};  // unit, right-hand frame
  std::string weak_handshape, weak_location_name;
  glm::vec3 weak_location{0.0f};  // right-hand frame (mirrored for the left hand)
  glm::vec3 weak_palm{0.0f, 1.0f, 0.0f}, weak_fingers{0.0f, 0.0f, 1.0f};
  std::vector<std::string> face;  // expression names
  std::string head;               // "", nod, shake, tilt, forward
  std::string gaze;               // "", addressee, hands, up, down, side
  float duration = 0.5f;          // nominal stroke duration, seconds
};

struct SignTake {
  std::string name;
  std::string title;
  std::vector<std::string> utterances;
};

struct SignLexicon {
  std::map<std::string, glm::vec3> locations;
  std::map<std::string, Handshape> handshapes;
  std::map<std::string, Expression> expressions;
  std::map<std::string, SignDescription> signs;
  std::vector<std::string> sign_order;  // glosses in file order
  std::vector<SignTake> takes;
  float face_training_seconds = 40.0f;  // [face_training] seconds: length of the face-training take
};

// Direction words ("up", "out+contra") to a unit vector in the right hand's frame (contra = +x).
Result<glm::vec3> parse_direction(std::string_view words, std::string_view where);

Result<SignLexicon> parse_sign_lexicon(std::string_view toml_text, std::string_view source);
Result<SignLexicon> load_sign_lexicon(const std::filesystem::path& path);

}  // namespace signcom::synth
