// A learner's section of a run checkpoint: the network configuration's hash, the online and
// target weights, Adam's moments and step counts, the exploration RNG, the update count, and
// the auxiliary heads' weights, moments and RNGs.
//
//   agent::Writer w;  w.open(path);                 // agent/serialize.h
//   agent::learner_save(L, w);  w.section_end();
//   agent::Reader r(path);
//   agent::learner_load(L2, r);  r.section_end();   // L2 built with the same network and agent
//   agent::learner_hash(L2) == agent::learner_hash(L);    // bit for bit (agent/learner.h)
//
// learner_load throws agent::FormatError with one line when the bytes belong to another
// network configuration or agent (a head that one side has and the other lacks).
#pragma once

#include "agent/learner.h"

namespace agent {

class Writer;
class Reader;
void learner_save(const Learner& L, Writer& w);
void learner_load(Learner& L, Reader& r);

}  // namespace agent
