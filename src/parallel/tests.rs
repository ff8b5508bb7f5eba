use super::*;

#[test]
fn the_parts_are_runs_of_whole_blocks_in_order_as_even_as_they_can_be() {
    let blocks = Blocks::new(10 * BLOCK_SAMPLES + 5);
    assert_eq!(blocks.count(), 11);
    assert_eq!(
        blocks.samples(10),
        10 * BLOCK_SAMPLES..10 * BLOCK_SAMPLES + 5
    );
    assert_eq!(
        blocks.samples(11),
        10 * BLOCK_SAMPLES + 5..10 * BLOCK_SAMPLES + 5
    );
    assert_eq!(blocks.parts(3), vec![0..4, 4..8, 8..11]);
    assert_eq!(blocks.parts(1), vec![0..11]);
    assert_eq!(blocks.parts(0), vec![0..11]);
    assert_eq!(blocks.parts(20).len(), 11);
    assert_eq!(
        blocks.samples_of(&(4..8)),
        4 * BLOCK_SAMPLES..8 * BLOCK_SAMPLES
    );
    // no samples: one empty block
    let none = Blocks::new(0);
    assert_eq!((none.count(), none.samples(0)), (1, 0..0));
    assert_eq!(none.parts(7), vec![0..1]);
}

#[test]
fn the_parts_of_a_long_pass_follow_its_length() {
    assert_eq!(part_count(0), 1);
    assert_eq!(part_count(2 * PARALLEL_MIN_SAMPLES - 1), 1);
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    assert_eq!(part_count(2 * PARALLEL_MIN_SAMPLES), cores.clamp(1, 2));
    assert_eq!(part_count(usize::MAX), cores.clamp(1, MAX_PARTS));
}

/// Values whose sum's rounding depends on the order they are added in: a large level, small
/// steps, and spikes.
fn awkward_values(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let f = i as f64;
            48_000.0 + 0.1 * (f * 0.37).sin() + if i % 997 == 3 { 1e9 } else { 0.0 }
        })
        .collect()
}

/// A float sum's bits, in 1, 2, 3 and 7 parts of the product's blocks. The values are made
/// for the grouping to show: block 0 sums to 10¹⁶ (whose ulp is 2), each of the 14 others to
/// exactly 1, so that the left fold over the blocks gives 10¹⁶ (each 1 is lost to the tie's
/// rounding to even) while any part after the first that adds two of its blocks first gives
/// more.
#[test]
fn a_sum_in_blocks_has_the_same_bits_in_any_number_of_parts() {
    let n = 15 * BLOCK_SAMPLES;
    let mut values = vec![1.0 / BLOCK_SAMPLES as f64; n];
    values[..BLOCK_SAMPLES].fill(0.0);
    values[0] = 1e16;
    let sum = || {
        fold_blocks(
            &values,
            |block, _| block.iter().sum::<f64>(),
            |a: f64, b| a + b,
        )
    };
    let bits: Vec<u64> = TEST_PART_COUNTS
        .iter()
        .map(|&parts| with_parts(parts, BLOCK_SAMPLES, sum).to_bits())
        .collect();
    assert!(bits.iter().all(|&b| b == bits[0]), "{bits:?}");
    assert_eq!(f64::from_bits(bits[0]), 1e16);
    assert_eq!(sum().to_bits(), bits[0]);
    // each part's blocks summed first, then the parts: other bits, which the test would see
    let blocks = Blocks::new(n);
    for parts in &TEST_PART_COUNTS[1..] {
        let by_parts: f64 = blocks
            .parts(*parts)
            .into_iter()
            .map(|run| {
                blocks
                    .sums(&values, run, |b, _| b.iter().sum::<f64>())
                    .iter()
                    .sum::<f64>()
            })
            .sum();
        assert_ne!(by_parts.to_bits(), bits[0], "{parts} parts");
    }
}

/// Each block is given its items and the index of its first; the merge sees the blocks in
/// order.
#[test]
fn each_block_knows_where_it_starts_and_the_merge_keeps_the_order() {
    let items: Vec<usize> = (0..1003).collect();
    for parts in TEST_PART_COUNTS {
        let runs = with_parts(parts, 64, || {
            fold_blocks(
                &items,
                |block, first| {
                    assert!(block.iter().enumerate().all(|(i, &x)| x == first + i));
                    vec![(first, block.len())]
                },
                |mut a, b| {
                    a.extend(b);
                    a
                },
            )
        });
        // 15 whole blocks, then the last 43 items
        let want: Vec<(usize, usize)> = (0..15).map(|b| (64 * b, 64)).chain([(960, 43)]).collect();
        assert_eq!(runs, want, "{parts} parts");
    }
    // no items: one empty block
    let empty: [usize; 0] = [];
    assert_eq!(
        fold_blocks(&empty, |b, first| (b.len(), first), |a, _| a),
        (0, 0)
    );
}

#[test]
fn a_map_in_parts_is_the_map_in_one_pass() {
    let items: Vec<u32> = (0..1003).collect();
    let one: Vec<u64> = items.iter().map(|&i| u64::from(i) * 3 + 1).collect();
    for parts in TEST_PART_COUNTS {
        let mapped = with_parts(parts, 64, || {
            map_in_parts(&items, |&i| u64::from(i) * 3 + 1)
        });
        assert_eq!(mapped, one, "{parts} parts");
    }
    assert_eq!(map_in_parts(&items, |&i| u64::from(i) * 3 + 1), one);
    assert!(map_in_parts(&[] as &[u32], |&i| i).is_empty());
}

/// What a scheduler outside the process does (each worker its run of blocks, then one merge)
/// gives the bits of the pass in this process.
#[test]
fn the_blocks_summed_by_parts_elsewhere_and_merged_give_the_pass() {
    let values = awkward_values(5 * BLOCK_SAMPLES + 7);
    let block = |b: &[f64], _: usize| b.iter().sum::<f64>();
    let here = fold_blocks(&values, block, |a, b| a + b);
    let blocks = Blocks::new(values.len());
    for parts in TEST_PART_COUNTS {
        let sums: Vec<f64> = blocks
            .parts(parts)
            .into_iter()
            .flat_map(|run| blocks.sums(&values, run, block))
            .collect();
        let merged = merge_in_order(sums, |a, b| a + b).unwrap();
        assert_eq!(merged.to_bits(), here.to_bits(), "{parts} parts");
    }
    assert_eq!(merge_in_order(Vec::<f64>::new(), |a, b| a + b), None);
}
