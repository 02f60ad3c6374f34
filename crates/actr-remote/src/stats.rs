//! ACT-R's statistics helpers `correlation` and `mean-deviation`, in single
//! precision as the reference computes them.

use crate::value::ActValue;

/// The numbers of a (possibly nested) list, flattened; `None` if any
/// element is not a number.
pub fn flatten_numbers(v: &ActValue) -> Option<Vec<f32>> {
    let mut out = Vec::new();
    fn walk(v: &ActValue, out: &mut Vec<f32>) -> bool {
        match v {
            ActValue::List(items) => items.iter().all(|i| walk(i, out)),
            ActValue::Nil => true,
            v => match v.as_f64() {
                Some(f) => {
                    out.push(f as f32);
                    true
                }
                None => false,
            },
        }
    }
    walk(v, &mut out).then_some(out)
}

/// Pearson's r: mean of products minus product of means, over the product
/// of the standard deviations (a zero divisor counts as 1), over the
/// shorter list.
pub fn correlation(results: &[f32], data: &[f32]) -> f32 {
    let n = results.len().min(data.len());
    if n == 0 {
        return 0.0;
    }
    let nf = n as f32;
    let (mut sx, mut sy, mut sxy, mut sxx, mut syy) = (0f32, 0f32, 0f32, 0f32, 0f32);
    for (&x, &y) in results.iter().zip(data).take(n) {
        sx += x;
        sy += y;
        sxy += x * y;
        sxx += x * x;
        syy += y * y;
    }
    let (mx, my) = (sx / nf, sy / nf);
    let nonzero = |d: f32| if d == 0.0 { 1.0 } else { d };
    let sdx = nonzero((sxx / nf - mx * mx).max(0.0).sqrt());
    let sdy = nonzero((syy / nf - my * my).max(0.0).sqrt());
    (sxy / nf - mx * my) / (sdx * sdy)
}

/// Root mean square deviation: sqrt((Σx² + Σy² − 2Σxy) / n), over the
/// shorter list.
pub fn mean_deviation(results: &[f32], data: &[f32]) -> f32 {
    let n = results.len().min(data.len());
    if n == 0 {
        return 0.0;
    }
    let (mut sxx, mut syy, mut sxy) = (0f32, 0f32, 0f32);
    for (&x, &y) in results.iter().zip(data).take(n) {
        sxx += x * x;
        syy += y * y;
        sxy += x * y;
    }
    ((sxx + syy - 2.0 * sxy) / n as f32).max(0.0).sqrt()
}

/// The printed line: `CORRELATION:  0.977` (a 6-wide, 3-decimal field).
pub fn correlation_line(r: f32) -> String {
    format!("CORRELATION: {r:6.3}\n")
}

/// The printed line: `MEAN DEVIATION: 26.842`.
pub fn mean_deviation_line(d: f32) -> String {
    format!("MEAN DEVIATION: {d:6.3}\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    // The choice-rt transcript: means of the four cells against the targets.
    const MEANS: [f64; 4] = [710.0, 779.0, 701.25, 808.666_666_666_666_6];
    const TARGET: [f32; 4] = [680.0, 760.0, 690.0, 770.0];

    #[test]
    fn choice_rt_figures() {
        let means: Vec<f32> = MEANS.iter().map(|&m| m as f32).collect();
        let r = correlation(&means, &TARGET);
        assert_eq!(ActValue::Float(r).to_json_text(), "0.9774061");
        assert_eq!(correlation_line(r), "CORRELATION:  0.977\n");
        let d = mean_deviation(&means, &TARGET);
        assert_eq!(ActValue::Float(d).to_json_text(), "26.84213");
        assert_eq!(mean_deviation_line(d), "MEAN DEVIATION: 26.842\n");
    }

    #[test]
    fn flattening_and_degenerate_lists() {
        let v = ActValue::List(vec![
            ActValue::List(vec![ActValue::Int(1), ActValue::Int(2)]),
            ActValue::Float(3.0),
        ]);
        assert_eq!(flatten_numbers(&v), Some(vec![1.0, 2.0, 3.0]));
        assert_eq!(
            flatten_numbers(&ActValue::List(vec![ActValue::Str("x".into())])),
            None
        );
        // A constant list has a zero deviation: the divisor counts as 1.
        assert_eq!(correlation(&[1.0, 1.0], &[1.0, 2.0]), 0.0);
        assert_eq!(mean_deviation(&[1.0, 2.0, 3.0], &[1.0, 2.0]), 0.0);
    }
}
