# Every library's and test program's sources, written once for the main build and the
# sanitized builds (fuzz/, sanitize/): ftquad_sources(ROOT) sets FTQUAD_<PART>_SOURCES (and
# FTQUAD_<LAYER>_TESTS) to absolute paths under ROOT.
function(ftquad_sources root)
  set(common common/config.cpp common/io.cpp common/percentile.cpp common/thread_pool.cpp common/local_port.cpp)
  set(robot robot/robot.cpp robot/actuators.cpp)
  set(terrain terrain/terrain.cpp terrain/tiles.cpp)
  set(env env/scene.cpp env/env_config.cpp env/command.cpp env/steering.cpp env/randomization.cpp env/failure.cpp
      env/observation.cpp env/reward.cpp env/vec_env.cpp env/layout.cpp env/physics_bench.cpp env/sim_fault.cpp
      env/episodes.cpp)
  # rl's files without LibTorch (docs/extending.md: rl's parts).
  set(rl_spec rl/modules/net_spec.cpp rl/algorithm/method.cpp rl/runner/schedule.cpp rl/runner/curriculum.cpp
      rl/runner/penalty_curriculum.cpp rl/runner/metrics.cpp rl/runner/progress.cpp rl/runner/train_run.cpp)
  # The networks and their files: what reading a checkpoint or policy.pt takes.
  set(rl_checkpoint rl/modules/normalizer.cpp rl/modules/mlp.cpp rl/modules/temporal_conv.cpp rl/modules/adaptor.cpp
      rl/modules/cnn_adaptor.cpp rl/modules/tcn_adaptor.cpp rl/modules/networks.cpp rl/checkpoint/checkpoint.cpp
      rl/checkpoint/archive_check.cpp)
  set(rl rl/storage/rollout.cpp rl/algorithm/ppo.cpp rl/algorithm/adaptor_regression.cpp
      rl/runner/policy_actor.cpp rl/runner/evaluate.cpp rl/parallel/data_parallel.cpp rl/runner/trainer.cpp)
  set(eval_stats eval/episode_record.cpp eval/agent.cpp eval/stats.cpp eval/survival.cpp eval/protocol_kind.cpp
      eval/fixed_length.cpp eval/protocols.cpp eval/latent_study.cpp eval/result.cpp eval/svg.cpp eval/gait.cpp eval/report_inputs.cpp eval/report_tables.cpp
      eval/report_table1.cpp eval/report_table2.cpp eval/report_table3.cpp eval/report_page.cpp eval/report_charts.cpp)
  set(eval eval/agent_loader.cpp eval/reproduce.cpp eval/reproduce_runner.cpp)
  # deploy's parts (docs/extending.md), each a library. wire: the robot protocols' and the A1's
  # wire formats and the history reader, untrusted input (the fuzz targets compile it).
  set(deploy_wire deploy/wire/ftquad_protocol.cpp deploy/wire/packet_auth.cpp deploy/wire/udp.cpp
      deploy/wire/unitree_a1.cpp deploy/wire/unitree_go2.cpp deploy/wire/history.cpp)
  # The Go2's DDS topics: the one part that links Cyclone DDS (cmake/dds.cmake).
  set(deploy_dds deploy/wire/unitree_go2_dds.cpp)
  set(deploy_robots deploy/robots/robot_interface.cpp deploy/robots/realtime.cpp deploy/robots/sim_robot.cpp
      deploy/robots/sim_server.cpp deploy/robots/a1_robot.cpp deploy/robots/go2_robot.cpp)
  set(deploy_control deploy/control/deploy_info.cpp deploy/control/safety.cpp deploy/control/command_source.cpp
      deploy/control/controller.cpp deploy/control/policy_graph.cpp deploy/control/policy_runtime.cpp)
  set(deploy_export deploy/export/policy_export.cpp)
  set(viewer viewer/renderer.cpp viewer/look.cpp viewer/video.cpp viewer/gamepad.cpp)
  set(cli cli/config_options.cpp cli/info.cpp cli/rollout.cpp cli/bench.cpp cli/bench_learn.cpp cli/op_profile.cpp
      cli/train.cpp cli/launcher.cpp cli/eval.cpp cli/analysis.cpp cli/signals.cpp cli/export.cpp cli/infer.cpp
      cli/bench_infer.cpp cli/simrobot.cpp cli/deploy.cpp cli/play.cpp)
  foreach(part common robot terrain env rl_spec rl_checkpoint rl eval_stats eval deploy_wire deploy_dds deploy_robots deploy_control
          deploy_export viewer cli)
    list(TRANSFORM ${part} PREPEND ${root}/src/ftquad/)
    string(TOUPPER ${part} name)
    set(FTQUAD_${name}_SOURCES ${${part}} PARENT_SCOPE)
  endforeach()
  # Each layer's tests (tests/ mirrors src/).
  set(core core/test_config.cpp core/test_robot.cpp core/test_terrain.cpp core/test_env.cpp core/test_episodes.cpp
      core/test_failure.cpp core/test_sim_fault.cpp core/test_go2.cpp)
  set(rl rl/test_rl.cpp rl/test_data_parallel.cpp)
  set(eval eval/test_eval.cpp)
  set(deploy deploy/test_export.cpp deploy/test_controller.cpp deploy/test_protocol.cpp deploy/test_robots.cpp
      deploy/test_unitree_a1.cpp deploy/test_unitree_go2.cpp deploy/test_command_source.cpp
      deploy/test_legged_sdk.cpp)
  set(cli cli/test_cli.cpp cli/test_crash.cpp cli/test_deploy_cli.cpp cli/test_steering_cli.cpp cli/test_a1_cli.cpp cli/test_go2_cli.cpp)
  foreach(layer core rl eval deploy cli)
    list(TRANSFORM ${layer} PREPEND ${root}/tests/)
    string(TOUPPER ${layer} name)
    set(FTQUAD_${name}_TESTS ${${layer}} PARENT_SCOPE)
  endforeach()
endfunction()
