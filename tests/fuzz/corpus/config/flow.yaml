ground: {th_dist: 0.07, n_iter: 5}
backend: auto
