//! Handles: small `Copy` newtypes, so that an index into the bodies can never be taken for an
//! index into the points, the joints, the loads or the coordinates. Their fields are private:
//! a handle is made only where its table is built (`new`) and read back with `index`.

macro_rules! handle {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub(crate) struct $name(usize);

        impl $name {
            /// The handle of entry `i` of its table.
            pub(crate) fn new(i: usize) -> Self {
                $name(i)
            }

            /// Its place in its table.
            pub(crate) fn index(self) -> usize {
                self.0
            }
        }
    };
}

handle!(
    /// A body of the model (ground is not a body).
    BodyId
);
handle!(
    /// A point: fixed in a body, or a ground point.
    PointId
);
handle!(
    /// A joint of the model.
    JointId
);
handle!(
    /// A load of the model.
    LoadId
);
handle!(
    /// A generalized coordinate of the model.
    CoordId
);
