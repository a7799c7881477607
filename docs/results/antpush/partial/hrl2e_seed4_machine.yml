- run: hrl2e-AntPush-v0_1
  from_step: 0
  machine:
    cpu: AMD EPYC
    cpu_flags:
    - avx2
    - avx512f
    - fma
    logical_cpus: 2
    platform: Linux-7.3.0-fc-v793-x86_64-with-glibc2.36
    python: 3.11.7
    torch_threads: 1
    mkl: true
    cuda_device: null
    environment: {}
    packages:
      torch: 2.13.0+cpu
      numpy: 2.4.6
      mujoco: 4.2.0
      gymnasium: 1.4.0
      gymnasium-robotics: 1.4.2
      stable-baselines3: 2.9.2
      sb3-contrib: 2.9.2
      rl-zoo3: 2.9.2
      sb3-hrl2e: 0.1.0
