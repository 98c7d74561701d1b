"""The test suite; its folders mirror src/bikemodels (whipple/, braking/, tyre/,
native/ for _native, cli/) and codegen/; oracles/ holds independent references."""
