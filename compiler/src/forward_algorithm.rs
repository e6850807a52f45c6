//! The user's choice of forward-dynamics algorithm (issue 13): by default the compiler builds
//! the cheaper of `LᵀDL` and the articulated-body algorithm by exact operation count
//! (`dynamics::forward`); `GenerateOptions::forward_algorithm`, `Config::forward_algorithm` and
//! `--forward-algorithm` force one. E0129 refuses a forced algorithm the model does not have.

use crate::diag::Diagnostic;
use crate::dynamics::forward::Algorithm;
use crate::model::Model;

/// Which forward-dynamics algorithm to generate.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Hash)]
pub enum ForwardAlgorithm {
    /// The cheaper by exact operation count (the default).
    #[default]
    Auto,
    /// `M = LᵀDL` from the tips and two sparse triangular solves.
    Ltdl,
    /// The articulated-body algorithm on the DAG.
    Aba,
}

impl ForwardAlgorithm {
    /// `"auto"`, `"ltdl"` or `"aba"`, as in `--forward-algorithm`.
    pub fn name(self) -> &'static str {
        match self {
            ForwardAlgorithm::Auto => "auto",
            ForwardAlgorithm::Ltdl => "ltdl",
            ForwardAlgorithm::Aba => "aba",
        }
    }

    /// The forcing of `dynamics::Options::forward_algorithm` (`None`: by count).
    pub fn forced(self) -> Option<Algorithm> {
        match self {
            ForwardAlgorithm::Auto => None,
            ForwardAlgorithm::Ltdl => Some(Algorithm::Ltdl),
            ForwardAlgorithm::Aba => Some(Algorithm::Aba),
        }
    }
}

impl std::str::FromStr for ForwardAlgorithm {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "auto" => Ok(ForwardAlgorithm::Auto),
            "ltdl" => Ok(ForwardAlgorithm::Ltdl),
            "aba" => Ok(ForwardAlgorithm::Aba),
            other => Err(format!(
                "unknown forward-dynamics algorithm `{other}` (expected auto, ltdl or aba)"
            )),
        }
    }
}

/// E0129 when `alg` is forced on a model whose generated forward dynamics (selected:
/// `selected`) cannot be built by it: a closed chain has none (the trait's numeric default), and
/// a model with mimic joints has only `LᵀDL` on the elimination tree of `M_r` (no ABA).
pub(crate) fn refusal(model: &Model, alg: ForwardAlgorithm, selected: bool) -> Option<Diagnostic> {
    if !selected || alg == ForwardAlgorithm::Auto {
        return None;
    }
    let (what, help) = if model.mechanism.is_some() {
        (
            "a closed-chain mechanism has no generated forward dynamics",
            "its `ForwardDynamics` is the runtime's numeric default: use `auto`, or leave `forward_dynamics` out",
        )
    } else if model.has_mimic() && alg == ForwardAlgorithm::Aba {
        (
            "the articulated-body algorithm is not built for mimic joints",
            "their forward dynamics is `LᵀDL` on the elimination tree of `M_r`: use `auto` or `ltdl`",
        )
    } else {
        return None;
    };
    Some(
        Diagnostic::error(
            "E0129",
            format!(
                "forward algorithm `{}` cannot be forced here: {what}",
                alg.name()
            ),
        )
        .help(help),
    )
}
