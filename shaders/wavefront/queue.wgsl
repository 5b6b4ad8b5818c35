// Appending to a queue with one atomic a subgroup instead of one a lane (on lavapipe 1.09x the
// stages' speed, docs/perf.md), where the adapter has subgroup operations (src/gpu/shader.rs).
// A storage pointer cannot be passed to a function, so the caller adds to its counter:
//     let a = subgroup_appenders(appends, subgroup_lane);
//     var base = 0u;
//     if a.leader { base = atomicAdd(&counter, countOneBits(a.ballot)); }
//     let slot = subgroup_slot(a, base, subgroup_lane);

#if SUBGROUPS
// The subgroup's lanes that append, and whether this one adds their count (the lowest of them).
struct SubgroupAppend {
    ballot: u32,
    leader: bool,
}

fn subgroup_appenders(appends: bool, subgroup_lane: u32) -> SubgroupAppend {
    let ballot = subgroupBallot(appends).x;
    return SubgroupAppend(ballot, ballot != 0u && firstTrailingBit(ballot) == subgroup_lane);
}

// This lane's slot: the base its leader got, plus its rank among the appending lanes.
fn subgroup_slot(a: SubgroupAppend, base: u32, subgroup_lane: u32) -> u32 {
    return subgroupMax(base) + countOneBits(a.ballot & ((1u << subgroup_lane) - 1u));
}
#endif
