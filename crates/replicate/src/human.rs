//! Human data to compare with (being written).

/// Mean PAO per environment and run index, as people walked it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HumanData {
    /// (environment, [(run index, mean PAO)]) in file order.
    pub curves: Vec<(String, Vec<(usize, f64)>)>,
}

/// How well a model curve fits the human one.
#[derive(Clone, Debug, PartialEq)]
pub struct HumanFit {
    pub env: String,
    pub strategy: String,
    /// Number of run indices compared.
    pub n: usize,
    /// ACT-R's `correlation` (Pearson r; 0 when a variance is 0).
    pub correlation: f64,
    /// ACT-R's `mean-deviation` (root mean square deviation).
    pub mean_deviation: f64,
}
