// ARKit face capture as a base animation: the CSV that Epic's Live Link Face
// app records (Timecode, BlendShapeCount, the 52 ARKit blendshapes, then head
// and eye rotations), with its channels matched to the base's pose names.
//
// The same shape has three usual spellings: EyeBlinkLeft (the CSV),
// eyeBlinkLeft (Apple's ARKit docs) and eyeBlink_L (ICT-FaceKit and many
// rigs). Matching compares normalised names, so MouthLeft finds ICT's
// `mouthLeft` and EyeBlinkLeft finds `eyeBlink_L`. ICT splits browInnerUp and
// cheekPuff into _L/_R halves and has no tongueOut; a one-sided channel with
// no match of its own drives every side the base has.
#pragma once
#include "facetransfer/base_model.h"

#include <array>
#include <map>
#include <string>
#include <vector>

namespace ft {

/// The 52 ARKit blendshapes as Live Link Face names its columns, in its order.
extern const std::array<const char*, 52> kArkitShapeNames;
/// Head and eye rotation columns that follow them; no pose of a base can
/// stand for a rotation, so they are reported as ignored.
extern const std::array<const char*, 9> kLiveLinkRotationNames;

/// The comparison key of a shape name: first letter lower-case and a side
/// suffix (Left, Right, _L, _R, _l, _r, .L, .R, _Left, _Right) as _L / _R:
/// "EyeBlinkLeft", "eyeBlinkLeft" and "eyeBlink_L" all give "eyeBlink_L";
/// "MouthLeft" and "mouthLeft" give "mouth_L". Compare keys case-insensitively.
std::string normalizeShapeName(const std::string& name);

/// A user's channel -> pose overrides: `{"CSVName": "pose", "Other": ["a", "b"],
/// "Ignored": ""}`. \throw InputError naming the file and the entry.
using ShapeMap = std::map<std::string, std::vector<std::string>>;
ShapeMap readShapeMap(const std::string& path);

struct ChannelMapping {
  std::vector<std::string> channels;      ///< as given
  std::vector<std::vector<int>> poses;    ///< per channel: the base poses it drives
  std::vector<std::string> unmapped;      ///< shape channels that drive nothing
  std::vector<std::string> rotations;     ///< rotation channels, ignored
  std::vector<std::string> ignoredByMap;  ///< channels the map sets to ""
  std::vector<std::string> notes;         ///< partial or one-to-many matches, unused map entries
  size_t mappedCount() const;
};

/// Matches channel names to pose names. Map entries win; then, per channel,
/// the same name, the same name with the first letter's case ignored, the same
/// normalised name, and for a channel without a side, the base's _L and _R
/// halves of it. A normalised name that two poses share is left unmapped (and
/// noted) rather than guessed. \throw InputError (naming `mapFile`) for a map
/// entry whose pose the base does not have.
ChannelMapping mapChannels(const std::vector<std::string>& channels, const std::vector<std::string>& poseNames,
                           const ShapeMap& map = {}, const std::string& mapFile = "");

/// A Live Link Face CSV, as read.
struct LiveLinkTake {
  std::string file;
  std::vector<std::string> channels;        ///< every column but Timecode and BlendShapeCount
  std::vector<double> times;                ///< seconds from the first row
  std::vector<std::vector<double>> values;  ///< [row][channel]
  std::string firstTimecode;
};

/// Timecodes are HH:MM:SS:FF or HH:MM:SS:FF.fff (FF frames at `fps`, .fff a
/// fraction of a frame; ';' before FF is accepted too). \throw InputError
/// naming the file, the line and the problem: no Timecode column, a row with
/// another column count, a value that is not a number, a frame number not
/// below fps, a timecode that does not increase.
LiveLinkTake readLiveLinkCsv(const std::string& path, double fps = 60);
LiveLinkTake parseLiveLinkCsv(const std::string& text, const std::string& file, double fps = 60);

/// A weight-driven Sequence over `poseCount` poses: each pose's weight is the
/// sum of the channels mapped to it.
Sequence liveLinkSequence(const LiveLinkTake& take, const ChannelMapping& mapping, size_t poseCount);

}  // namespace ft
