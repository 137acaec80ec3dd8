// EAF 3.0 writer (see eaf_writer.h). Elements follow the EAFv3.0 schema's order: HEADER,
// TIME_ORDER, TIER*, LINGUISTIC_TYPE*, LANGUAGE, CONSTRAINT*, CONTROLLED_VOCABULARY*.

#include "eaf_writer.h"

#include <algorithm>
#include <map>

namespace signcom::synth {
namespace {

std::string xml_escape(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

std::vector<std::string> gram_classes() {
  return {"noun", "verb", "pronoun", "question", "adjective", "adverb", "interjection", "letter"};
}

std::string eaf_text(const std::vector<TakeAnnotation>& annotations, const std::string& media) {
  // Time slots: one per distinct (annotation, bound), in time order.
  std::vector<std::int64_t> times;
  for (const TakeAnnotation& a : annotations) {
    times.push_back(a.start_ms);
    times.push_back(a.end_ms);
  }
  std::vector<std::size_t> idx(times.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return times[a] < times[b]; });
  std::vector<std::size_t> slot_of(times.size());
  for (std::size_t k = 0; k < idx.size(); ++k) slot_of[idx[k]] = k + 1;

  std::string out;
  out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out +=
      "<ANNOTATION_DOCUMENT AUTHOR=\"signcom-dbtool synth corpus\" DATE=\"2011-01-01T00:00:00+00:00\" "
      "FORMAT=\"3.0\" VERSION=\"3.0\" xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
      "xsi:noNamespaceSchemaLocation=\"http://www.mpi.nl/tools/elan/EAFv3.0.xsd\">\n";
  out += "    <HEADER MEDIA_FILE=\"\" TIME_UNITS=\"milliseconds\">\n";
  out +=
      "        <LINKED_FILE_DESCRIPTOR LINK_URL=\"" + xml_escape(media) + "\" MIME_TYPE=\"text/plain\"/>\n";
  out += "        <PROPERTY NAME=\"lastUsedAnnotationId\">" + std::to_string(annotations.size() * 3) +
         "</PROPERTY>\n";
  out += "    </HEADER>\n    <TIME_ORDER>\n";
  for (std::size_t k = 0; k < idx.size(); ++k)
    out += "        <TIME_SLOT TIME_SLOT_ID=\"ts" + std::to_string(k + 1) + "\" TIME_VALUE=\"" +
           std::to_string(times[idx[k]]) + "\"/>\n";
  out += "    </TIME_ORDER>\n";

  struct TierDef {
    const char* id;
    const char* type;
    const char* parent;
  };
  static constexpr TierDef kTiers[] = {
      {"RH-gloss", "gloss", nullptr},        {"LH-gloss", "gloss", nullptr},
      {"Face", "nonmanual", nullptr},        {"Gaze", "gaze", nullptr},
      {"Sentence", "utterance", nullptr},    {"Phonetic", "phonetic", "RH-gloss"},
      {"GramClass", "gramclass", "RH-gloss"}};
  std::size_t next_id = 1;
  std::map<std::size_t, std::string> rh_ids;  // annotation index -> id
  for (const TierDef& t : kTiers) {
    out += std::string("    <TIER LINGUISTIC_TYPE_REF=\"") + t.type + "\"";
    if (t.parent != nullptr) out += std::string(" PARENT_REF=\"") + t.parent + "\"";
    out += " PARTICIPANT=\"signer\" TIER_ID=\"" + std::string(t.id) + "\"";
    std::string body;
    if (t.parent == nullptr) {
      for (std::size_t i = 0; i < annotations.size(); ++i) {
        const TakeAnnotation& a = annotations[i];
        if (a.tier != t.id) continue;
        const std::string id = "a" + std::to_string(next_id++);
        if (a.tier == "RH-gloss") rh_ids[i] = id;
        body += "        <ANNOTATION>\n            <ALIGNABLE_ANNOTATION ANNOTATION_ID=\"" + id +
                "\" TIME_SLOT_REF1=\"ts" + std::to_string(slot_of[2 * i]) + "\" TIME_SLOT_REF2=\"ts" +
                std::to_string(slot_of[2 * i + 1]) + "\">\n                <ANNOTATION_VALUE>" +
                xml_escape(a.value) +
                "</ANNOTATION_VALUE>\n            </ALIGNABLE_ANNOTATION>\n        </ANNOTATION>\n";
      }
    } else {
      const bool phon = std::string_view(t.id) == "Phonetic";
      for (const auto& [i, ref] : rh_ids) {
        const TakeAnnotation& a = annotations[i];
        const std::string& value = phon ? a.phonetic : a.gram_class;
        const std::string id = "a" + std::to_string(next_id++);
        std::string cve;
        if (!phon) cve = " CVE_REF=\"cve_" + value + "\"";
        body += "        <ANNOTATION>\n            <REF_ANNOTATION ANNOTATION_ID=\"" + id +
                "\" ANNOTATION_REF=\"" + ref + "\"" + cve + ">\n                <ANNOTATION_VALUE>" +
                xml_escape(value) +
                "</ANNOTATION_VALUE>\n            </REF_ANNOTATION>\n        </ANNOTATION>\n";
      }
    }
    out += body.empty() ? "/>\n" : ">\n" + body + "    </TIER>\n";
  }
  out +=
      "    <LINGUISTIC_TYPE GRAPHIC_REFERENCES=\"false\" LINGUISTIC_TYPE_ID=\"gloss\" "
      "TIME_ALIGNABLE=\"true\"/>\n";
  out +=
      "    <LINGUISTIC_TYPE GRAPHIC_REFERENCES=\"false\" LINGUISTIC_TYPE_ID=\"nonmanual\" "
      "TIME_ALIGNABLE=\"true\"/>\n";
  out +=
      "    <LINGUISTIC_TYPE GRAPHIC_REFERENCES=\"false\" LINGUISTIC_TYPE_ID=\"gaze\" "
      "TIME_ALIGNABLE=\"true\"/>\n";
  out +=
      "    <LINGUISTIC_TYPE GRAPHIC_REFERENCES=\"false\" LINGUISTIC_TYPE_ID=\"utterance\" "
      "TIME_ALIGNABLE=\"true\"/>\n";
  out +=
      "    <LINGUISTIC_TYPE CONSTRAINTS=\"Symbolic_Association\" GRAPHIC_REFERENCES=\"false\" "
      "LINGUISTIC_TYPE_ID=\"phonetic\" TIME_ALIGNABLE=\"false\"/>\n";
  out +=
      "    <LINGUISTIC_TYPE CONSTRAINTS=\"Symbolic_Association\" CONTROLLED_VOCABULARY_REF=\"GramClassCV\" "
      "GRAPHIC_REFERENCES=\"false\" LINGUISTIC_TYPE_ID=\"gramclass\" TIME_ALIGNABLE=\"false\"/>\n";
  out +=
      "    <LANGUAGE LANG_DEF=\"http://cdb.iso.org/lg/CDB-00138502-001\" LANG_ID=\"eng\" "
      "LANG_LABEL=\"English (eng)\"/>\n";
  out +=
      "    <CONSTRAINT DESCRIPTION=\"Time subdivision of parent annotation's time interval, no time gaps "
      "allowed "
      "within this interval\" STEREOTYPE=\"Time_Subdivision\"/>\n";
  out +=
      "    <CONSTRAINT DESCRIPTION=\"Symbolic subdivision of a parent annotation. Annotations refering to "
      "the same "
      "parent are ordered\" STEREOTYPE=\"Symbolic_Subdivision\"/>\n";
  out +=
      "    <CONSTRAINT DESCRIPTION=\"1-1 association with a parent annotation\" "
      "STEREOTYPE=\"Symbolic_Association\"/>\n";
  out +=
      "    <CONSTRAINT DESCRIPTION=\"Time alignable annotations within the parent annotation's time "
      "interval, gaps "
      "are allowed\" STEREOTYPE=\"Included_In\"/>\n";
  out += "    <CONTROLLED_VOCABULARY CV_ID=\"GramClassCV\">\n";
  out += "        <DESCRIPTION LANG_REF=\"eng\">Grammatical class of a sign</DESCRIPTION>\n";
  for (const std::string& c : gram_classes())
    out += "        <CV_ENTRY_ML CVE_ID=\"cve_" + c + "\">\n            <CVE_VALUE DESCRIPTION=\"" + c +
           "\" LANG_REF=\"eng\">" + c + "</CVE_VALUE>\n        </CV_ENTRY_ML>\n";
  out += "    </CONTROLLED_VOCABULARY>\n</ANNOTATION_DOCUMENT>\n";
  return out;
}

}  // namespace signcom::synth
