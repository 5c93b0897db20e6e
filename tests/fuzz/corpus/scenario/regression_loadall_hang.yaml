, -0.9, 0.0, 1.3, 0on: {delta: [0.0,!0.3, 0.0], stpmma stays near zero
