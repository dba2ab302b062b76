//! The artifact format: round trip, corruption (every single-byte flip in the header,
//! structure and trailer, a dense sample through the weights), truncation at every
//! length, non-finite weights, and shape and spec mismatches.

use shared::artifact::{
    Ablation, Artifact, ArtifactError, FORMAT_VERSION, HEADER_LEN, Layer, OwnedArtifact, Param, TensorId, crc32,
};
use shared::{BLOCKSWORLD_GROUPS, ROBOT_GROUPS};

/// The smallest model the shapes allow: 32 x 32 images, the robot's three groups.
fn small() -> OwnedArtifact {
    OwnedArtifact::random(32, &ROBOT_GROUPS, true, 7)
}

fn reseal(bytes: &mut [u8]) {
    let end = bytes.len() - 4;
    let crc = crc32(&bytes[..end]);
    bytes[end..].copy_from_slice(&crc.to_le_bytes());
}

#[test]
fn round_trip_is_equal_and_slice_encoding_matches() {
    for (side, groups, pose) in [(32, &ROBOT_GROUPS[..], true), (64, &BLOCKSWORLD_GROUPS[..], false)] {
        let owned = OwnedArtifact::random(side, groups, pose, 1);
        let view = owned.view();
        let bytes = view.encode_to_vec().unwrap();
        let back = Artifact::decode(&bytes).unwrap();
        assert_eq!(back, view);
        assert_eq!(back.meta.ablation, Ablation::Full);
        let mut buf = vec![0u8; bytes.len() + 100];
        let n = view.encode(&mut buf).unwrap();
        assert_eq!(&buf[..n], &bytes[..]);
        assert_eq!(view.encode(&mut buf[..n - 1]), Err(ArtifactError::BufferTooSmall));
        // An owned copy of the decoded view is the artifact that was encoded.
        assert_eq!(OwnedArtifact::from_view(&back), owned);
    }
}

#[test]
fn different_weights_give_different_bytes() {
    let a = OwnedArtifact::random(32, &ROBOT_GROUPS, true, 1).view().encode_to_vec().unwrap();
    let b = OwnedArtifact::random(32, &ROBOT_GROUPS, true, 2).view().encode_to_vec().unwrap();
    assert_ne!(a, b);
}

fn flip_is_detected(bytes: &mut [u8], i: usize, mask: u8) {
    bytes[i] ^= mask;
    let result = Artifact::decode(bytes).map(|_| ());
    bytes[i] ^= mask;
    match result {
        Ok(_) => panic!("flip of byte {i} by {mask:#04x} went unnoticed"),
        Err(
            ArtifactError::BadMagic
            | ArtifactError::UnsupportedVersion { .. }
            | ArtifactError::Truncated { .. }
            | ArtifactError::TrailingBytes { .. }
            | ArtifactError::ChecksumMismatch { .. },
        ) => {}
        Err(other) => panic!("flip of byte {i}: unexpected error class {other:?}"),
    }
}

#[test]
fn single_byte_flips_are_detected() {
    let mut bytes = small().view().encode_to_vec().unwrap();
    let n = bytes.len();
    // Every byte of the header, the postcard structure before the first weights, and
    // the end (last layers, K, covariances, checksum); a stride through the weights in
    // between (every byte there is covered by the same CRC, which detects any burst of
    // up to 32 bits, so the sample guards the code path, not the arithmetic).
    let head = 3072.min(n);
    let tail = n.saturating_sub(3072);
    let mut checked = 0;
    for i in (0..head).chain(tail..n).chain((head..tail).step_by(127)) {
        flip_is_detected(&mut bytes, i, 0x01);
        checked += 1;
    }
    for (k, i) in (0..n).step_by(997).enumerate() {
        flip_is_detected(&mut bytes, i, 1 << (k % 8));
        flip_is_detected(&mut bytes, i, 0xFF);
    }
    assert!(checked > 9000, "checked {checked} positions of {n}");
}

#[test]
fn header_fields_have_their_own_errors() {
    let bytes = small().view().encode_to_vec().unwrap();
    let mut c = bytes.clone();
    c[0] = b'Y';
    assert_eq!(Artifact::decode(&c), Err(ArtifactError::BadMagic));
    let mut c = bytes.clone();
    c[8..10].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
    assert_eq!(
        Artifact::decode(&c),
        Err(ArtifactError::UnsupportedVersion { found: FORMAT_VERSION + 1, supported: FORMAT_VERSION })
    );
    let mut c = bytes.clone();
    c.push(0);
    assert!(matches!(Artifact::decode(&c), Err(ArtifactError::TrailingBytes { .. })));
    let mut c = bytes.clone();
    let last = c.len() - 1;
    c[last] ^= 0x80;
    assert!(matches!(Artifact::decode(&c), Err(ArtifactError::ChecksumMismatch { .. })));
    assert!(matches!(Artifact::decode(b"PNG\x89 not an artifact at all"), Err(ArtifactError::BadMagic)));
}

#[test]
fn truncation_at_every_length_is_rejected() {
    let bytes = small().view().encode_to_vec().unwrap();
    for len in 0..bytes.len() {
        match Artifact::decode(&bytes[..len]) {
            Err(ArtifactError::Truncated { needed, len: l }) => {
                assert_eq!(l, len);
                assert!(needed > len);
            }
            other => panic!("truncated to {len}: {other:?}"),
        }
    }
}

#[test]
fn nan_weight_is_rejected_with_its_tensor() {
    let owned = small();
    let bytes = owned.view().encode_to_vec().unwrap();
    let view = Artifact::decode(&bytes).unwrap();
    // Find where operator 1's hidden weights sit in the file and poison value 5.
    let w = view.operators[1].hidden.weight.as_bytes();
    let at = w.as_ptr() as usize - bytes.as_ptr() as usize + 5 * 4;
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        let mut c = bytes.clone();
        c[at..at + 4].copy_from_slice(&bad.to_le_bytes());
        reseal(&mut c);
        assert_eq!(
            Artifact::decode(&c),
            Err(ArtifactError::NonFiniteWeight {
                tensor: TensorId { layer: Layer::OperatorHidden(1), param: Param::Weight },
                index: 5
            })
        );
    }
    // The exporter refuses to write one in the first place.
    let mut bad = owned.clone();
    bad.convs[2].bias[0..4].copy_from_slice(&f32::NAN.to_le_bytes());
    let err = bad.view().encode_to_vec().unwrap_err();
    assert_eq!(
        err,
        ArtifactError::NonFiniteWeight {
            tensor: TensorId { layer: Layer::EncoderConv(2), param: Param::Bias },
            index: 0
        }
    );
    assert!(err.to_string().contains("encoder.conv[2].bias"), "{err}");
}

#[test]
fn shape_and_scale_errors_are_typed() {
    let mut a = small();
    a.encoder_dense[0].weight.truncate(a.encoder_dense[0].weight.len() - 4);
    assert!(matches!(
        a.view().validate(),
        Err(ArtifactError::ShapeMismatch { tensor: TensorId { layer: Layer::EncoderFc, param: Param::Weight }, .. })
    ));

    let mut a = small();
    a.gaussians[2].labels[1].std = 0.0;
    assert_eq!(
        a.view().validate(),
        Err(ArtifactError::NonPositiveScale {
            tensor: TensorId { layer: Layer::Gaussians(2), param: Param::Value },
            index: 1
        })
    );

    let mut a = small();
    a.movement.moving[0] = -1.0;
    assert!(matches!(a.view().validate(), Err(ArtifactError::NonPositiveScale { .. })));

    let mut a = small();
    a.vocabulary.groups[1] = a.vocabulary.groups[0];
    assert!(matches!(a.view().validate(), Err(ArtifactError::BadVocabulary { group: Some(_) })));

    let mut a = small();
    a.operators.pop();
    assert!(matches!(a.view().validate(), Err(ArtifactError::BadVocabulary { .. })));
}

#[test]
fn object_heads_take_one_input_or_two() {
    // One input is the paper's linear head; two, a quadratic head on (z[k], z[k]^2).
    let with_inputs = |inputs: usize| {
        let mut a = small();
        let n = a.vocabulary.object_heads[1].label_count();
        a.object_heads[1] = shared::artifact::OwnedLayer::new(inputs, n, &vec![0.5; inputs * n], &vec![0.0; n]);
        a
    };
    assert_eq!(with_inputs(1).view().validate(), Ok(()));
    assert_eq!(with_inputs(2).view().validate(), Ok(()));
    assert!(matches!(
        with_inputs(3).view().validate(),
        Err(ArtifactError::ShapeMismatch {
            tensor: TensorId { layer: Layer::ObjectHead(1), param: Param::Weight },
            expected: 1,
            found: 3
        })
    ));
}

#[test]
fn a_binary_refuses_an_artifact_for_other_shapes() {
    let bytes = small().view().encode_to_vec().unwrap();
    let a = Artifact::decode(&bytes).unwrap();
    a.check_spec::<32, 3>().unwrap();
    assert!(matches!(a.check_spec::<128, 3>(), Err(ArtifactError::SpecMismatch { .. })));
    assert!(matches!(a.check_spec::<32, 6>(), Err(ArtifactError::SpecMismatch { .. })));
}

#[test]
fn payload_starts_after_the_header() {
    let bytes = small().view().encode_to_vec().unwrap();
    let declared = u32::from_le_bytes(bytes[10..14].try_into().unwrap()) as usize;
    assert_eq!(bytes.len(), HEADER_LEN + declared + 4);
}

/// Channel counts from the file near `u32::MAX` used to overflow the mismatch message's
/// product (a panic in debug); they are a shape mismatch like any other.
#[test]
fn huge_channel_counts_are_a_shape_mismatch_not_an_overflow() {
    let mut a = small();
    a.convs[1].inputs = u32::MAX;
    a.convs[1].outputs = u32::MAX;
    match a.view().encode_to_vec() {
        Err(ArtifactError::ShapeMismatch { found, .. }) => assert_eq!(found, usize::MAX),
        Ok(bytes) => match Artifact::decode(&bytes) {
            Err(ArtifactError::ShapeMismatch { found, .. }) => assert_eq!(found, usize::MAX),
            other => panic!("expected a shape mismatch, got {other:?}"),
        },
        Err(other) => panic!("expected a shape mismatch, got {other:?}"),
    }
}
