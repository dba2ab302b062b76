//! Gradient checks of the network through the loss: autodiff against central finite
//! differences, unknown labels giving no gradient, and the export's weight layout. They
//! need both the model and the loss, so they live in neither.
use burn::module::Param;
use burn::prelude::*;
use rand_chacha::ChaCha8Rng;
use rand_core::SeedableRng;

use crate::net::loss::{Weights, loss_terms};
use crate::net::model::{HeadInput, Net, NetConfig, host, uniforms};
use crate::training::data::{Batch, UNKNOWN};

const CFG: NetConfig = NetConfig {
    side: 32,
    groups: 2,
    object_heads: Vec::new(),
    quadratic_heads: false,
    decoder_side: 8,
    decoder_width: 4,
};

fn config() -> NetConfig {
    NetConfig { object_heads: vec![3, 2], ..CFG }
}

/// Two objects, both ordered pairs; relation labels as given.
fn batch(pair_labels: [[i8; 2]; 2]) -> Batch {
    let mut b = Batch::default();
    b.n = 2;
    b.object_labels = vec![[1, 0, UNKNOWN, UNKNOWN], [2, 1, UNKNOWN, UNKNOWN]];
    b.target = vec![0, 1];
    b.referent = vec![1, 0];
    b.pair_labels = pair_labels.iter().map(|l| [l[0], l[1], UNKNOWN, UNKNOWN, UNKNOWN, UNKNOWN]).collect();
    b
}

fn inputs(device: &Device) -> (Tensor<4>, Tensor<4>, Tensor<1, Int>, Tensor<1, Int>) {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let x: Tensor<4> =
        Tensor::from_data(TensorData::new(uniforms(&mut rng, 2 * 5 * 32 * 32, 0.5), [2, 5, 32, 32]), device) + 0.5;
    let t: Tensor<4> =
        Tensor::from_data(TensorData::new(uniforms(&mut rng, 2 * 5 * 64, 0.5), [2, 5, 8, 8]), device) + 0.5;
    let idx = |v: Vec<i64>| Tensor::<1, Int>::from_data(TensorData::new(v, [2]), device);
    (x, t, idx(vec![0, 1]), idx(vec![1, 0]))
}

/// The loss without R: KL and the label terms are O(1), so f32 finite differences
/// resolve the encoder's and operators' gradients (R's hundreds would drown them).
const NO_R: Weights = Weights { alpha: 0.0, beta: 1.0, gamma_obj: 10.0, gamma_rel: 10.0 };
/// R alone, for the decoder.
const ONLY_R: Weights = Weights { alpha: 1.0, beta: 0.0, gamma_obj: 0.0, gamma_rel: 0.0 };

fn loss_with(net: &Net, b: &Batch, device: &Device, w: Weights) -> Tensor<1> {
    let (x, t, ti, ri) = inputs(device);
    loss_terms(&net.forward(x, ti, ri, None, Some(8), HeadInput::Sample), b, Some(t), w).total
}

fn loss_of(net: &Net, b: &Batch, device: &Device) -> Tensor<1> {
    loss_with(net, b, device, Weights { alpha: 1.0, beta: 1.0, gamma_obj: 1.0, gamma_rel: 1.0 })
}

fn bump<const D: usize>(p: &Param<Tensor<D>>, i: usize, h: f32) -> Param<Tensor<D>> {
    let t = p.val();
    let dims = t.dims();
    let mut v = host(t.clone());
    v[i] += h;
    Param::from_tensor(Tensor::from_data(TensorData::new(v, dims), &t.device()))
}

/// Indices of the `k` largest |gradient| entries (where f32 differences resolve best).
fn largest(g: &[f32], k: usize) -> Vec<usize> {
    let mut i: Vec<usize> = (0..g.len()).collect();
    i.sort_by(|&a, &b| g[b].abs().total_cmp(&g[a].abs()));
    i.truncate(k);
    i
}

/// Central differences of the loss for the largest-gradient entries of one parameter,
/// against autodiff. `get` picks the parameter out of a network.
fn check_param<const D: usize>(
    name: &str,
    net: &Net,
    get: impl Fn(&mut Net) -> &mut Param<Tensor<D>>,
    w: Weights,
    b: &Batch,
) -> usize {
    let ad = net.devices()[0].clone();
    let grads = loss_with(net, b, &ad, w).backward();
    let mut probe = net.clone();
    let g = host(get(&mut probe).val().grad(&grads).expect("gradient"));
    let plain = Device::flex();
    let base = net.valid();
    let h = 1e-2;
    let mut checked = 0;
    for i in largest(&g, 3) {
        let mut up = base.clone();
        let p = get(&mut up).clone();
        *get(&mut up) = bump(&p, i, h);
        let mut down = base.clone();
        *get(&mut down) = bump(&p, i, -h);
        let lu = loss_with(&up, b, &plain, w).into_scalar::<f32>();
        let ld = loss_with(&down, b, &plain, w).into_scalar::<f32>();
        let fd = (lu - ld) / (2.0 * h);
        let err = (g[i] - fd).abs();
        assert!(
            err <= 0.02 * g[i].abs().max(fd.abs()) + 1e-3,
            "{name}[{i}]: analytic {} vs finite difference {fd}",
            g[i]
        );
        checked += usize::from(g[i].abs() > 0.05);
    }
    checked
}

#[test]
fn gradients_match_finite_differences() {
    let ad = Device::flex().autodiff();
    let net = Net::new(&config(), &ad, 11);
    let b = batch([[0, 1], [1, UNKNOWN]]);
    let mut checked = 0;
    checked += check_param("enc_convs[0].weight", &net, |n| &mut n.enc_convs[0].weight, NO_R, &b);
    checked += check_param("enc_mu.weight", &net, |n| &mut n.enc_mu.weight, NO_R, &b);
    checked += check_param("enc_ln_var.weight", &net, |n| &mut n.enc_ln_var.weight, NO_R, &b);
    checked += check_param("op_hidden[1].weight", &net, |n| &mut n.op_hidden[1].weight, NO_R, &b);
    checked += check_param("op_mu[0].weight", &net, |n| &mut n.op_mu[0].weight, NO_R, &b);
    checked += check_param("group_heads[0].weight", &net, |n| &mut n.group_heads[0].weight, NO_R, &b);
    checked += check_param("object_heads[0].weight", &net, |n| &mut n.object_heads[0].weight, NO_R, &b);
    checked += check_param("dec_convs[3].weight", &net, |n| &mut n.dec_convs[3].weight, ONLY_R, &b);
    // R is O(100), so f32 differences resolve only its larger gradients: the last layer's.
    checked += check_param("dec_convs[3].bias", &net, |n| n.dec_convs[3].bias.as_mut().unwrap(), ONLY_R, &b);
    assert!(checked >= 12, "only {checked} entries had a gradient large enough to mean something");
}

#[test]
fn unknown_relation_labels_give_the_relation_heads_no_gradient() {
    let ad = Device::flex().autodiff();
    let net = Net::new(&config(), &ad, 5);
    let unknown = loss_of(&net, &batch([[UNKNOWN; 2]; 2]), &ad).backward();
    let known = loss_of(&net, &batch([[0, 1], [1, 0]]), &ad).backward();
    for g in 0..2 {
        let w = &net.group_heads[g].weight;
        let zero = w.val().grad(&unknown).map_or(0.0, |t| host(t).iter().map(|v| v.abs()).sum::<f32>());
        assert_eq!(zero, 0.0, "group head {g} got a gradient from unknown labels");
        let some = w.val().grad(&known).map_or(0.0, |t| host(t).iter().map(|v| v.abs()).sum::<f32>());
        assert!(some > 0.0, "group head {g} got no gradient from known labels");
    }
}

#[test]
fn export_layers_transpose_dense_weights_to_out_by_in() {
    let d = Device::flex();
    let net = Net::new(&config(), &d, 1);
    let layers = net.export_layers();
    // 5 convs, 3 encoder dense, 3 per group, a head per group, a head per attribute.
    assert_eq!(layers.len(), 5 + 3 + 3 * 2 + 2 + 2);
    let (i, o, w, _) = &layers[6];
    assert_eq!((*i, *o), (256, 8));
    let burn_w = host(net.enc_mu.weight.val());
    assert_eq!(w[3 * 256 + 17], burn_w[17 * 8 + 3]);
}
