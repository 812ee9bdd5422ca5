#include "map/map.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <unordered_map>

#include "feature/descriptor_distance.h"

namespace panoair::map {

void SortUniqueIds(std::vector<LandmarkId>* ids) {
  if (ids->empty()) return;
  const auto [lowest, highest] = std::minmax_element(ids->begin(), ids->end());
  const LandmarkId base = *lowest, range = *highest - *lowest + 1;
  // Ids are handed out in increasing order, so those of a local map span a few times their
  // count: one bit each over that span replaces the n log n sort (5 % of a monocular run's CPU
  // went to sorting them, docs/BENCHMARKS.md, session 27).
  if (range / 64 > ids->size() + 1024) {
    std::sort(ids->begin(), ids->end());
    ids->erase(std::unique(ids->begin(), ids->end()), ids->end());
    return;
  }
  std::vector<std::uint64_t> bits(static_cast<std::size_t>(range / 64 + 1), 0);
  for (LandmarkId id : *ids) bits[(id - base) / 64] |= std::uint64_t{1} << ((id - base) % 64);
  ids->clear();
  for (std::size_t w = 0; w < bits.size(); ++w) {
    for (std::uint64_t word = bits[w]; word != 0; word &= word - 1) {
      ids->push_back(base + 64 * w + static_cast<LandmarkId>(std::countr_zero(word)));
    }
  }
}

KeyframeId Map::AddKeyframe(std::unique_ptr<Keyframe> keyframe) {
  const KeyframeId id = next_keyframe_id_++;
  keyframe->id = id;
  keyframe->landmarks.resize(keyframe->features.sets.size());
  for (std::size_t s = 0; s < keyframe->features.sets.size(); ++s) {
    keyframe->landmarks[s].resize(keyframe->features.sets[s].keypoints.size(), kNoId);
  }
  if (first_keyframe_ == kNoId) first_keyframe_ = id;
  last_keyframe_ = id;
  keyframes_.emplace(id, std::move(keyframe));
  return id;
}

LandmarkId Map::AddLandmark(const Eigen::Vector3d& p_w, KeyframeId keyframe, FeatureRef ref) {
  const Keyframe* kf = this->keyframe(keyframe);
  if (kf == nullptr) throw std::logic_error("AddLandmark: unknown keyframe");
  auto lm = std::make_unique<Landmark>();
  const LandmarkId id = next_landmark_id_++;
  lm->id = id;
  lm->p_w = p_w;
  lm->type = kf->features.sets[ref.set].type;
  lm->reference_keyframe = keyframe;
  lm->first_keyframe = keyframe;
  if (landmark_index_.size() <= id) landmark_index_.resize(id + 1, nullptr);
  landmark_index_[id] = lm.get();
  landmarks_.emplace(id, std::move(lm));
  AddObservation(id, keyframe, ref);
  UpdateLandmarkAppearance(id);
  return id;
}

void Map::AddObservation(LandmarkId landmark, KeyframeId keyframe, FeatureRef ref) {
  Landmark* lm = mutable_landmark(landmark);
  Keyframe* kf = mutable_keyframe(keyframe);
  assert(lm && kf && ref.valid());
  assert(kf->features.sets[ref.set].type == lm->type);
  // A keyframe sees a landmark through one keypoint only.
  auto existing = lm->observations.find(keyframe);
  if (existing != lm->observations.end()) {
    kf->landmarks[existing->second.set][existing->second.index] = kNoId;
  }
  const LandmarkId previous = kf->landmarks[ref.set][ref.index];
  if (previous != kNoId && previous != landmark) {
    if (Landmark* old = mutable_landmark(previous)) old->observations.erase(keyframe);
  }
  kf->landmarks[ref.set][ref.index] = landmark;
  lm->observations[keyframe] = ref;
}

int Map::EraseObservation(LandmarkId landmark, KeyframeId keyframe) {
  Landmark* lm = mutable_landmark(landmark);
  if (lm == nullptr) return 0;
  auto it = lm->observations.find(keyframe);
  if (it != lm->observations.end()) {
    if (Keyframe* kf = mutable_keyframe(keyframe)) {
      kf->landmarks[it->second.set][it->second.index] = kNoId;
    }
    lm->observations.erase(it);
  }
  if (lm->reference_keyframe == keyframe && !lm->observations.empty()) {
    lm->reference_keyframe = lm->observations.begin()->first;
  }
  return lm->num_observations();
}

void Map::EraseLandmark(LandmarkId landmark) {
  auto it = landmarks_.find(landmark);
  if (it == landmarks_.end()) return;
  for (const auto& [kf_id, ref] : it->second->observations) {
    if (Keyframe* kf = mutable_keyframe(kf_id)) {
      if (kf->landmarks[ref.set][ref.index] == landmark) {
        kf->landmarks[ref.set][ref.index] = kNoId;
      }
    }
  }
  landmark_index_[landmark] = nullptr;
  landmarks_.erase(it);
}

void Map::ReplaceLandmark(LandmarkId from, LandmarkId into) {
  if (from == into) return;
  Landmark* src = mutable_landmark(from);
  Landmark* dst = mutable_landmark(into);
  if (src == nullptr || dst == nullptr) return;
  const auto observations = src->observations;
  for (const auto& [kf_id, ref] : observations) {
    Keyframe* kf = mutable_keyframe(kf_id);
    if (kf == nullptr) continue;
    if (dst->observations.count(kf_id)) {
      kf->landmarks[ref.set][ref.index] = kNoId;
    } else {
      kf->landmarks[ref.set][ref.index] = into;
      dst->observations[kf_id] = ref;
    }
  }
  dst->visible_count += src->visible_count;
  dst->found_count += src->found_count;
  src->observations.clear();
  landmark_index_[from] = nullptr;
  landmarks_.erase(from);
  UpdateLandmarkAppearance(into);
}

void Map::EraseKeyframe(KeyframeId keyframe) {
  if (keyframe == first_keyframe_) return;
  auto it = keyframes_.find(keyframe);
  if (it == keyframes_.end()) return;
  Keyframe* kf = it->second.get();
  for (std::size_t s = 0; s < kf->landmarks.size(); ++s) {
    for (LandmarkId lm_id : kf->landmarks[s]) {
      if (lm_id == kNoId) continue;
      if (Landmark* lm = mutable_landmark(lm_id)) {
        lm->observations.erase(keyframe);
        if (lm->reference_keyframe == keyframe && !lm->observations.empty()) {
          lm->reference_keyframe = lm->observations.begin()->first;
        }
      }
    }
  }
  for (const auto& [other, weight] : kf->covisibility) {
    if (Keyframe* o = mutable_keyframe(other)) {
      o->covisibility.erase(keyframe);
      o->covisible_sorted.erase(
          std::remove(o->covisible_sorted.begin(), o->covisible_sorted.end(), keyframe),
          o->covisible_sorted.end());
    }
  }
  // Spanning tree: the children hang on to the erased keyframe's parent.
  Keyframe* parent = mutable_keyframe(kf->parent);
  for (KeyframeId child_id : kf->children) {
    if (Keyframe* child = mutable_keyframe(child_id)) {
      child->parent = kf->parent;
      if (parent) parent->children.insert(child_id);
    }
  }
  if (parent) parent->children.erase(keyframe);
  // KeyframePose keeps answering for it, from the keyframes before and after it in time.
  ErasedKeyframe erased;
  const Keyframe* older = it != keyframes_.begin() ? std::prev(it)->second.get() : nullptr;
  const Keyframe* newer = std::next(it) != keyframes_.end() ? std::next(it)->second.get() : nullptr;
  if (older != nullptr) {
    erased.older = older->id;
    erased.T_older_erased = older->T_w_b.Inverse() * kf->T_w_b;
  }
  if (newer != nullptr) {
    erased.newer = newer->id;
    erased.T_newer_erased = newer->T_w_b.Inverse() * kf->T_w_b;
  }
  if (older != nullptr && newer != nullptr) {
    const double span = static_cast<double>(newer->t_ns - older->t_ns);
    erased.newer_weight = span > 0.0 ? static_cast<double>(kf->t_ns - older->t_ns) / span : 0.5;
  }
  if (erased.older != kNoId || erased.newer != kNoId) erased_[keyframe] = erased;
  if (kf->inertial) RelinkInertialChain(*kf);
  if (last_keyframe_ == keyframe) {
    last_keyframe_ = std::prev(it) == keyframes_.end() ? kNoId : std::prev(it)->first;
  }
  keyframes_.erase(it);
}

void Map::RelinkInertialChain(const Keyframe& erased) {
  const KeyframeInertial& inertial = *erased.inertial;
  Keyframe* previous = mutable_keyframe(inertial.previous);
  Keyframe* next = mutable_keyframe(inertial.next);
  if (previous != nullptr && previous->inertial) {
    previous->inertial->next = next != nullptr ? next->id : kNoId;
  }
  if (next == nullptr || !next->inertial) return;
  next->inertial->previous = previous != nullptr ? previous->id : kNoId;
  if (previous == nullptr) {
    next->inertial->from_previous.reset();  // the chain now starts at `next`
  } else if (next->inertial->from_previous != nullptr && inertial.from_previous != nullptr) {
    // The preintegration is shared with optimisers that copied it: merge into a copy.
    auto merged = std::make_shared<imu::Preintegrated>(*next->inertial->from_previous);
    merged->MergePrevious(*inertial.from_previous);
    next->inertial->from_previous = std::move(merged);
  }
}

void Map::Clear() {
  keyframes_.clear();
  landmarks_.clear();
  landmark_index_.clear();
  erased_.clear();
  first_keyframe_ = kNoId;
  last_keyframe_ = kNoId;
  imu_initialized_ = false;
}

void Map::ApplyScaledRotation(const core::SO3& R_new_old, double scale) {
  assert(std::isfinite(scale) && scale > 0.0);
  for (auto& [id, kf] : keyframes_) {
    kf->T_w_b =
        core::SE3(R_new_old * kf->T_w_b.so3(), scale * (R_new_old * kf->T_w_b.translation()));
    if (kf->inertial) kf->inertial->v_w = scale * (R_new_old * kf->inertial->v_w);
  }
  for (auto& [id, lm] : landmarks_) {
    lm->p_w = scale * (R_new_old * lm->p_w);
    lm->mean_view_w = R_new_old * lm->mean_view_w;
    lm->min_distance *= scale;
    lm->max_distance *= scale;
  }
  // T_neighbour_erased = T_w_neighbour^-1 T_w_erased: both rotations gain R_new_old on the left,
  // which cancels, and the relative translation scales.
  for (auto& [id, entry] : erased_) {
    entry.T_older_erased =
        core::SE3(entry.T_older_erased.so3(), scale * entry.T_older_erased.translation());
    entry.T_newer_erased =
        core::SE3(entry.T_newer_erased.so3(), scale * entry.T_newer_erased.translation());
  }
}

void Map::TransformBodyFrames(const core::SE3& T_old_new) {
  for (auto& [id, kf] : keyframes_) kf->T_w_b = kf->T_w_b * T_old_new;
  // T_neighbour_erased between two old bodies becomes T_new_old T_neighbour_erased T_old_new.
  const core::SE3 T_new_old = T_old_new.Inverse();
  for (auto& [id, entry] : erased_) {
    entry.T_older_erased = T_new_old * entry.T_older_erased * T_old_new;
    entry.T_newer_erased = T_new_old * entry.T_newer_erased * T_old_new;
  }
}

void Map::UpdateLandmarkAppearance(LandmarkId landmark) {
  Landmark* lm = mutable_landmark(landmark);
  if (lm == nullptr || lm->observations.empty()) return;
  // Distinctive descriptor: the observation with the least median distance to the others.
  std::vector<std::pair<const Keyframe*, FeatureRef>> obs;
  obs.reserve(lm->observations.size());
  for (const auto& [kf_id, ref] : lm->observations) {
    if (const Keyframe* kf = keyframe(kf_id)) obs.emplace_back(kf, ref);
  }
  if (obs.empty()) return;
  const std::size_t n = obs.size();
  std::size_t best = 0;
  if (n > 2) {
    std::vector<std::vector<float>> d(n, std::vector<float>(n, 0.f));
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = i + 1; j < n; ++j) {
        d[i][j] = d[j][i] = feature::DescriptorDistance(
            obs[i].first->features.sets[obs[i].second.set].descriptors, obs[i].second.index,
            obs[j].first->features.sets[obs[j].second.set].descriptors, obs[j].second.index,
            lm->type);
      }
    }
    float best_median = std::numeric_limits<float>::max();
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<float> row = d[i];
      std::nth_element(row.begin(), row.begin() + (n - 1) / 2, row.end());
      const float median = row[(n - 1) / 2];
      if (median < best_median) {
        best_median = median;
        best = i;
      }
    }
  }
  const auto& [best_kf, best_ref] = obs[best];
  lm->descriptor = best_kf->features.sets[best_ref.set].descriptors.row(best_ref.index).clone();

  // Mean viewing direction and the distance range of scale invariance (ORB-SLAM
  // UpdateNormalAndDepth), measured from the body origins.
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (const auto& [kf, ref] : obs) {
    normal += (lm->p_w - kf->T_w_b.translation()).normalized();
  }
  if (normal.norm() > 1e-12) lm->mean_view_w = normal.normalized();
  const Keyframe* ref_kf = keyframe(lm->reference_keyframe);
  if (ref_kf == nullptr) ref_kf = obs.front().first;
  const FeatureRef ref_ref =
      lm->observations.count(ref_kf->id) ? lm->observations.at(ref_kf->id) : obs.front().second;
  const double dist = (lm->p_w - ref_kf->T_w_b.translation()).norm();
  const int level = ref_kf->KeypointAt(ref_ref).level;
  const double level_scale = std::pow(options_.scale_factor, level);
  lm->max_distance = dist * level_scale;
  lm->min_distance = lm->max_distance / std::pow(options_.scale_factor, options_.num_levels - 1);
}

void Map::UpdateConnections(KeyframeId keyframe) {
  Keyframe* kf = mutable_keyframe(keyframe);
  if (kf == nullptr) return;
  std::map<KeyframeId, int> counts;
  for (const auto& set : kf->landmarks) {
    for (LandmarkId lm_id : set) {
      if (lm_id == kNoId) continue;
      const Landmark* lm = landmark(lm_id);
      if (lm == nullptr || lm->bad) continue;
      for (const auto& [other, ref] : lm->observations) {
        if (other != keyframe) ++counts[other];
      }
    }
  }
  // Drop this keyframe's old edges from its neighbours.
  for (const auto& [other, weight] : kf->covisibility) {
    if (Keyframe* o = mutable_keyframe(other)) o->covisibility.erase(keyframe);
  }
  kf->covisibility.clear();
  KeyframeId best = kNoId;
  int best_count = 0;
  for (const auto& [other, count] : counts) {
    if (count > best_count) {
      best_count = count;
      best = other;
    }
    if (count >= options_.covisibility_threshold) kf->covisibility[other] = count;
  }
  if (kf->covisibility.empty() && best != kNoId) kf->covisibility[best] = best_count;

  auto sort_neighbours = [this](Keyframe* k) {
    k->covisible_sorted.clear();
    for (const auto& [other, weight] : k->covisibility) k->covisible_sorted.push_back(other);
    // Heaviest first; ties by id keep the order reproducible.
    std::stable_sort(
        k->covisible_sorted.begin(), k->covisible_sorted.end(),
        [k](KeyframeId a, KeyframeId b) { return k->covisibility.at(a) > k->covisibility.at(b); });
  };
  for (const auto& [other, weight] : kf->covisibility) {
    if (Keyframe* o = mutable_keyframe(other)) {
      o->covisibility[keyframe] = weight;
      sort_neighbours(o);
    }
  }
  sort_neighbours(kf);

  if (kf->parent == kNoId && keyframe != first_keyframe_) {
    // Strongest neighbour that is older than this keyframe keeps the tree acyclic.
    for (KeyframeId other : kf->covisible_sorted) {
      if (other < keyframe) {
        kf->parent = other;
        mutable_keyframe(other)->children.insert(keyframe);
        break;
      }
    }
  }
}

core::SE3 Map::ErasedPose(const ErasedKeyframe& erased, const core::SE3* T_w_older,
                          const core::SE3* T_w_newer) {
  if (T_w_older == nullptr) return *T_w_newer * erased.T_newer_erased;
  if (T_w_newer == nullptr) return *T_w_older * erased.T_older_erased;
  return core::InterpolateDecoupled(*T_w_older * erased.T_older_erased,
                                    *T_w_newer * erased.T_newer_erased, erased.newer_weight);
}

core::SE3 Map::KeyframePose(KeyframeId id) const {
  if (const Keyframe* kf = keyframe(id)) return kf->T_w_b;
  // Depth first with an explicit stack: a run of consecutive culled keyframes makes a chain
  // as long as the run. A neighbour was live when its keyframe was erased, so the chain ends.
  std::unordered_map<KeyframeId, core::SE3> resolved;
  std::vector<KeyframeId> pending{id};
  while (!pending.empty()) {
    const KeyframeId top = pending.back();
    if (resolved.count(top)) {  // reached twice, by both neighbours of a later one
      pending.pop_back();
      continue;
    }
    auto it = erased_.find(top);
    if (it == erased_.end()) {
      throw std::out_of_range("Map::KeyframePose: unknown keyframe " + std::to_string(top));
    }
    const ErasedKeyframe& erased = it->second;
    const core::SE3* neighbour_poses[2] = {nullptr, nullptr};
    bool ready = true;
    const KeyframeId neighbours[2] = {erased.older, erased.newer};
    for (int i = 0; i < 2; ++i) {
      if (neighbours[i] == kNoId) continue;
      if (const Keyframe* kf = keyframe(neighbours[i])) {
        neighbour_poses[i] = &kf->T_w_b;
      } else if (auto done = resolved.find(neighbours[i]); done != resolved.end()) {
        neighbour_poses[i] = &done->second;
      } else {
        pending.push_back(neighbours[i]);
        ready = false;
      }
    }
    if (!ready) continue;
    resolved[top] = ErasedPose(erased, neighbour_poses[0], neighbour_poses[1]);
    pending.pop_back();
  }
  return resolved.at(id);
}

const Keyframe* Map::keyframe(KeyframeId id) const {
  auto it = keyframes_.find(id);
  return it == keyframes_.end() ? nullptr : it->second.get();
}
Keyframe* Map::mutable_keyframe(KeyframeId id) {
  auto it = keyframes_.find(id);
  return it == keyframes_.end() ? nullptr : it->second.get();
}
const Landmark* Map::landmark(LandmarkId id) const {
  return id < landmark_index_.size() ? landmark_index_[id] : nullptr;
}
Landmark* Map::mutable_landmark(LandmarkId id) {
  return id < landmark_index_.size() ? landmark_index_[id] : nullptr;
}

std::vector<LandmarkId> Map::LandmarksOf(KeyframeId keyframe, int min_observations) const {
  return LandmarksOf(std::vector<KeyframeId>{keyframe}, min_observations);
}

std::vector<LandmarkId> Map::LandmarksOf(const std::vector<KeyframeId>& keyframes,
                                         int min_observations) const {
  // Ids first, each landmark looked up once: the keyframes of a local map share most of theirs,
  // and every lookup walks the landmark tree.
  std::vector<LandmarkId> ids;
  for (KeyframeId k : keyframes) {
    const Keyframe* kf = keyframe(k);
    if (kf == nullptr) continue;
    for (const auto& set : kf->landmarks) {
      for (LandmarkId id : set) {
        if (id != kNoId) ids.push_back(id);
      }
    }
  }
  SortUniqueIds(&ids);
  ids.erase(std::remove_if(ids.begin(), ids.end(),
                           [&](LandmarkId id) {
                             const Landmark* lm = landmark(id);
                             return lm == nullptr || lm->bad ||
                                    lm->num_observations() < min_observations;
                           }),
            ids.end());
  return ids;
}

}  // namespace panoair::map
