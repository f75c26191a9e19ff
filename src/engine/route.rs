//! Which paths the engine takes: the one switch of every fast path. Operations take
//! [`Route::Auto`]; the tests take the others to hold each fast path to the path it stands in
//! for, bit for bit. Each route turns off one shortcut more than the one before it.

/// The paths a composite, or an operation built on the engine, may take.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
// The routes other than `Auto` are the tests' references.
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) enum Route {
    /// Every fast path where it applies: the route of every operation.
    Auto,
    /// Every pixel through the engine: the fast paths of the output stages (flat and deep
    /// rows) and of the reductions (cull's and consolidate's layered pixels, drop's whole
    /// lanes) off; the walk keeps its own.
    EngineOnly,
    /// As `EngineOnly`, and pixels of overlapping exponential volumes through the engine's
    /// general walk instead of the lean exponential walk.
    GeneralWalk,
    /// As `GeneralWalk`, and exponential walks in one pass instead of in batches.
    OnePass,
    /// As `OnePass`, and exponential spans from their pieces instead of the running sums.
    Pieces,
}

impl Route {
    /// True when the fast paths outside the walk (output rows, reductions) take what they can.
    #[inline]
    pub fn fast_paths(self) -> bool {
        self == Route::Auto
    }

    /// True when the walk tries the lean exponential walk first on pixels of volumes.
    #[inline]
    pub fn lean_walk(self) -> bool {
        matches!(self, Route::Auto | Route::EngineOnly)
    }

    /// True when exponential walks take their spans' exponentials in batches.
    #[inline]
    pub fn batches(self) -> bool {
        matches!(self, Route::Auto | Route::EngineOnly | Route::GeneralWalk)
    }

    /// True when exponential spans come from the running sums of the open volumes.
    #[inline]
    pub fn running_sums(self) -> bool {
        self != Route::Pieces
    }
}
