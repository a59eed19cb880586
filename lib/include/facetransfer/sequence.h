// METHOD.md §5: animation on the target. Weight tracks come from a timeline
// or from a weight-driven base sequence; frames are the target neutral plus
// the weighted sum of the transferred poses. Vertex-driven base sequences are
// carried over key by key, each key as a displacement from the first.
#pragma once
#include "facetransfer/base_model.h"
#include "facetransfer/mesh.h"
#include "facetransfer/progress.h"
#include "facetransfer/timeline.h"
#include "facetransfer/transfer.h"

#include <functional>
#include <string>
#include <vector>

namespace ft {

/// Morph weights over time, one column per pose.
struct WeightTrack {
  std::vector<double> times;
  std::vector<std::vector<double>> weights;  ///< [key][pose]
  bool step = false;
};

/// The timeline sampled at every frame from 0 to its duration (inclusive).
WeightTrack sampleTimeline(const Timeline& t, const std::vector<std::string>& poseNames);

/// target neutral + sum_i w_i * poses[i], skipping zero weights.
void evaluateFrame(const Points& neutral, const std::vector<Points>& poses,
                   const std::vector<double>& weights, Points& out);

/// Frames of a weight animation in float xyz (x0 y0 z0 x1 ...), the
/// precision of point caches and GPU buffers: frame f, made from weights[f],
/// goes to out + 3 * neutral.size() * f, and each value is evaluateFrame's
/// for those weights rounded to float. Work goes block of vertices by block
/// of vertices through every frame of the call, so each neutral and pose
/// block is read from memory once per call rather than once per frame: give
/// it batches of frames (bakeSequence does).
/// \throw InputError when a pose's vertex count is not the neutral's.
void bakeFrames(const Points& neutral, const std::vector<Points>& poses,
                const std::vector<std::vector<double>>& weights, float* out);

/// Fills `weights` (resized by the callee) with frame f's pose weights.
using FrameWeightsFn = std::function<void(size_t f, std::vector<double>& weights)>;
/// Receives frames first .. first+count-1 as bakeFrames writes them; the
/// buffer is reused for the next batch once the call returns.
using BakedFramesFn = std::function<void(size_t first, size_t count, const float* xyz)>;

/// `count` frames baked `batch` at a time (bakeFrames) into one reused
/// buffer of batch x 12 bytes per vertex, and handed to `consume` in order.
void bakeSequence(const Points& neutral, const std::vector<Points>& poses, size_t count,
                  const FrameWeightsFn& weightsOf, const BakedFramesFn& consume, size_t batch = 32);

/// Every base pose carried onto the target (target units), in base order.
std::vector<Points> transferPoses(const TransferSetup& setup, const BaseModel& base,
                                  const ProgressFn& progress = {});

/// Where time t falls among increasing key times: the frame there is
/// (1 - alpha) * key k0 + alpha * key k1. Before the first key it is key 0,
/// after the last the last key; with `step`, each key holds until the next.
struct KeyBlend {
  size_t k0 = 0, k1 = 0;
  double alpha = 0;
};
KeyBlend keyBlendAt(const std::vector<double>& times, double t, bool step);

/// The track's weights at time t, interpolated as keyBlendAt says.
std::vector<double> weightsAt(const WeightTrack& track, double t);

/// Frame times 0, 1/fps, 2/fps, ..., round(duration * fps) / fps.
std::vector<double> frameTimes(double duration, double fps);

/// A vertex-driven base sequence on the target: key k's displacement from
/// the rest (seq.rest, else key 0), transferred (one entry per key).
std::vector<Points> transferVertexSequence(const TransferSetup& setup, const Sequence& seq,
                                           const ProgressFn& progress = {});

/// Key k alone, as in transferVertexSequence: for streaming long sequences.
Points transferVertexKey(const TransferSetup& setup, const Sequence& seq, size_t k);

struct ObjSequenceOptions {
  std::string name = "frame";  ///< files are <name>_<frame>.obj
  int startFrame = 1;
  int padding = 4;
  double fps = 30;
};

/// Writes frames 0..count-1 as <dir>/<name>_<start+i>.obj (each atomically)
/// and <dir>/<name>.json, the manifest (frame rate, range, vertex count).
void writeObjSequence(const std::string& dir, const Mesh& mesh, size_t count,
                      const std::function<void(size_t, Points&)>& frame,
                      const ObjSequenceOptions& options, const ProgressFn& progress = {});

/// The name of frame i of a sequence, e.g. "frame_0001.obj".
std::string objSequenceFileName(const ObjSequenceOptions& o, size_t i);

}  // namespace ft
