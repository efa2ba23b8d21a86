# slb_lab: the one trial step (lab step, controller step, stop rules, what is recorded), the two
# executors of a trial (in process, over LCM), the two processes (slb-lab, slb-controller) and the
# Kortex arms' rack of slb-lab.
slb_add_library(NAME slb_lab
  SOURCES record.cc stop_rules.cc fault_report.cc lab_step.cc controller_step.cc virtual_trial.cc kortex_rack.cc sim_trial.cc stream_tally.cc lcm_trial.cc
          lab_process.cc controller_process.cc controller_summary.cc executors.cc wire_record.cc live_com_sup.cc
          stream_rates.cc
  DEPS slb_sim slb_gen3 slb_drivers slb_control slb_comm slb_store nlohmann_json::nlohmann_json)
