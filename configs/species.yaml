# Species keep-out table for the wildlife companion planner.
#
# Seeded from research/wildlife-approach.md §6(a) (the proposed table) and the
# study rows it cites in §3. Every number here is a SEED DEFAULT built on one
# or a few studies (often one airframe, one site): the research file marks the
# whole table as analysis, not as findings. Legal floors override the science
# defaults wherever they apply (they are marked `legal:` and confidence high).
#
# Row keys (loaded by companion.core.species.SpeciesTable.from_mapping; an unknown
# key or a wrong type is an error naming this file and species.<name>.<key>):
#   alert_radius_m          horizontal keep-out radius around the animal (m)
#   min_altitude_m          height above the animal below which the radius holds
#                           (m); null = no safe height: the keep-out has no lid
#   max_approach_speed_m_s  speed cap inside the caution ring (default 2 m/s,
#                           Hartmann et al. 2021, the only tested "good" value)
#   forbid_descent          no descending segment inside the caution ring
#   overflight_allowed      may the drone cross above min_altitude_m (default false)
#   caution_radius_m        default max(2 x alert_radius_m, alert_distance_m)
#   alert_distance_m        where a study gives a vigilance distance (widens the ring)
#   sphere                  legal floors written "in any direction": the keep-out is
#                           a sphere of alert_radius_m (min_altitude_m = the same)
#   provenance, confidence  citation; high | medium | low (how much the row rests on)
#   group, legal, notes, aliases
#
# Sources checked with the search tool on 2026-12-13 (pages corpus): Wilson,
# Amano & Fuller 2024 abstract (BES applied-ecology-resources 20240012147);
# Bech-Hansen et al. 2019 abstract (Cambridge Core, Bird Conserv. Int.);
# 50 CFR 222.31 / Fed. Reg. 2016-21277 (Hawaii humpback approach rule).

version: 1
# Detections whose classifier confidence is below this get the "unknown" row
# (research §5: species labels can be wrong > 40 % of the time).
min_confidence: 0.5

species:
  unknown:
    alert_radius_m: 150
    min_altitude_m: 120
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "precautionary principle (Hodgson & Koh 2016, Curr. Biol. 26:R404, doi 10.1016/j.cub.2016.04.001); research §6(a) unknown / low-confidence row"
    confidence: low
    notes: "also used for any detection below min_confidence"

  # --- African savanna mammals -------------------------------------------------
  african_elephant:
    group: african_megafauna
    aliases: [elephant, loxodonta_africana]
    alert_radius_m: 100
    min_altitude_m: 60
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "Bennitt et al. 2019 Sci. Rep. doi 10.1038/s41598-019-38610-x (responses < 60 m AGL and < 100 m horizontal); Hartmann, Fishlock & Leslie 2021 Koedoe doi 10.4102/koedoe.v63i1.1687 (2 m/s, angle <= 45 deg, launch 100 m); Carey-Douglas et al. 2025 (>= 120 m for observation)"
    confidence: medium
    notes: "prefer >= 120 m for observation; approach from downwind at <= 45 deg glide"
  giraffe_zebra_wildebeest:
    group: african_megafauna
    aliases: [giraffe, zebra, wildebeest, plains_zebra, blue_wildebeest]
    alert_radius_m: 100
    min_altitude_m: 60
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "Bennitt et al. 2019 Sci. Rep. doi 10.1038/s41598-019-38610-x (among the most responsive species); speed after Hartmann 2021"
    confidence: medium
  impala_lechwe_tsessebe:
    group: african_megafauna
    aliases: [impala, lechwe, tsessebe]
    alert_radius_m: 100
    min_altitude_m: 60
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "Bennitt et al. 2019 Sci. Rep. doi 10.1038/s41598-019-38610-x (less responsive; the default is kept)"
    confidence: medium

  # --- Other terrestrial mammals -----------------------------------------------
  guanaco:
    group: camelids
    aliases: [lama_guanicoe, guanaco_group]
    alert_radius_m: 350
    alert_distance_m: 344
    min_altitude_m: 120
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "Schroeder & Panebianco 2021 Sci. Rep. doi 10.1038/s41598-021-00234-5 (reaction thresholds 154 m solitary to 344 m mixed groups)"
    confidence: medium
    notes: "groups; a solitary animal reacted from 154 m (see guanaco_solitary)"
  guanaco_solitary:
    group: camelids
    alert_radius_m: 160
    alert_distance_m: 154
    min_altitude_m: 120
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "Schroeder & Panebianco 2021 Sci. Rep. doi 10.1038/s41598-021-00234-5 (solitary threshold 154 m)"
    confidence: medium
  moose:
    group: cervids
    aliases: [alces_alces, elk_eurasian]
    alert_radius_m: 100
    min_altitude_m: 60
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "Mayer et al. 2024 Wildl. Biol. doi 10.1002/wlb3.01213 (> 40 % of departures once the drone hovered < 50 m AGL); radius after Bennitt's 100 m"
    confidence: medium
  eastern_grey_kangaroo:
    group: macropods
    aliases: [kangaroo, macropus_giganteus]
    alert_radius_m: 100
    min_altitude_m: 60
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "Drones 3(2):41 doi 10.3390/drones3020041 (flight most likely at 30 m; advise 60-100 m AGL)"
    confidence: medium
  black_bear:
    group: bears
    aliases: [american_black_bear, ursus_americanus]
    alert_radius_m: 100
    min_altitude_m: 50
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "Ditmer et al. 2015 Curr. Biol. (heart-rate spikes at ~20 m AGL with little visible reaction); radius after Bennitt's 100 m"
    confidence: low
  wombat:
    group: wombats
    aliases: [common_wombat, vombatus_ursinus]
    alert_radius_m: 100
    min_altitude_m: 60
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "Headland et al. 2021 Ecol. Evol. doi 10.1002/ece3.7981 (every animal flown over responded; altitude-dependent, no threshold given)"
    confidence: low
    notes: "by night wombats mostly retreated rather than stood alert"
  koala:
    group: arboreal_marsupials
    aliases: [phascolarctos_cinereus]
    alert_radius_m: 50
    min_altitude_m: 30
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "Flinders Univ. captive study (Colombelli-Negrel), research/mission-anchors.md §6 (15 m: vigilance only, no heart-rate change)"
    confidence: low

  # --- Birds -------------------------------------------------------------------
  geese:
    group: waterfowl
    aliases: [goose, foraging_geese, pink_footed_goose, greylag_goose]
    alert_radius_m: 300
    alert_distance_m: 300
    min_altitude_m: 100
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "Bech-Hansen et al. 2019 Bird Conserv. Int. (24 foraging flocks; vigilance within ~300 m at 50-100 m altitude; recommend 100 m altitude, take-off ~500 m away)"
    confidence: medium
  shorebirds:
    group: shorebirds
    aliases: [shorebird, waders, bar_tailed_godwit, mixed_shorebirds]
    alert_radius_m: 100
    min_altitude_m: 60
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "Wilson, Amano & Fuller 2024 J. Appl. Ecol. (240 approaches, Moreton Bay: < 20 % flush probability above 60 m vertical; never below 30 m); Weston et al. 2020 J. Appl. Ecol. doi 10.1111/1365-2664.13575"
    confidence: medium
    notes: "mixed, non-breeding flocks; a flock containing Eastern Curlew takes the curlew row (the most sensitive species decides)"
  # Eastern Curlew: Wilson et al. could not approach it at ANY vertical distance
  # below the 120 m recreational ceiling without it taking flight, so there is no
  # safe height to put a lid at: min_altitude_m is null (the keep-out is an
  # unbounded cylinder and overflight is never allowed). "Do not approach" has
  # no distance in the source; 300 m is our margin, 2x the shorebird radius and
  # the same order as the goose/guanaco vigilance distances. Critically endangered.
  eastern_curlew:
    group: shorebirds
    aliases: [numenius_madagascariensis, far_eastern_curlew]
    alert_radius_m: 300
    min_altitude_m: null
    max_approach_speed_m_s: 2
    forbid_descent: true
    overflight_allowed: false
    provenance: "Wilson, Amano & Fuller 2024 J. Appl. Ecol. (flushed even at 120 m vertical distance; do not approach); radius is our margin"
    confidence: medium
  colonial_waterbirds:
    group: waterbirds
    aliases: [waterbird_colony, nesting_waterbirds, heron_colony, egret_colony]
    alert_radius_m: 100
    min_altitude_m: 61
    max_approach_speed_m_s: 3
    forbid_descent: true
    overflight_allowed: true
    provenance: "Sci. Rep. 2020 doi 10.1038/s41598-020-60543-z (Phantom 3 horizontal transects at 3-5 m/s; disturbance +53 % at 46 m, no colony-wide flight at >= 61 m); Vas et al. 2015 Biol. Lett. doi 10.1098/rsbl.2014.0754"
    confidence: medium
    notes: "overflight only as level transects; use colonial_waterbirds_gulls where Laughing Gulls nest"
  colonial_waterbirds_gulls:
    group: waterbirds
    aliases: [laughing_gull, gull_colony]
    alert_radius_m: 100
    min_altitude_m: 91
    max_approach_speed_m_s: 3
    forbid_descent: true
    overflight_allowed: true
    provenance: "Sci. Rep. 2020 doi 10.1038/s41598-020-60543-z (Laughing Gulls fled 125 % more even at 91 m)"
    confidence: low
  grey_crowned_crane:
    group: cranes
    aliases: [balearica_regulorum, crowned_crane]
    alert_radius_m: 50
    alert_distance_m: 38
    min_altitude_m: 50
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "Demmer et al. 2024 Ecol. Evol. doi 10.1002/ece3.10990 (evasive at ~23 m, 95 % CI 14-38 m; flocks barely responded above 50 m)"
    confidence: medium
    notes: "nests: oblique approaches only"
  adelie_penguin:
    group: penguins
    aliases: [pygoscelis_adeliae, adélie_penguin]
    alert_radius_m: 50
    min_altitude_m: 70
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "Ruemmler et al. 2016 and 2018 Polar Biol. (reactions even at the highest tested 50 m; no habituation to vertical flights)"
    confidence: medium
  gentoo_penguin:
    group: penguins
    aliases: [pygoscelis_papua]
    alert_radius_m: 50
    min_altitude_m: 50
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "Ruemmler et al. 2018 Polar Biol. (reactions from 30 m down; strong reaction to launches < 20 m away)"
    confidence: medium
  emperor_penguin:
    group: penguins
    aliases: [aptenodytes_forsteri]
    alert_radius_m: 50
    min_altitude_m: 70
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "emperor penguin overflight study (adults at >= 70 m same as control, quadcopter); Australian Antarctic Division 50 m pedestrian distance for breeding emperors"
    confidence: medium
    notes: "adults only: for chicks no safe height was found -- treat a creche as unknown or use a larger radius"

  # --- Marine mammals ----------------------------------------------------------
  chinstrap_penguin_fur_seal_leopard_seal:
    group: antarctic_marine
    aliases: [chinstrap_penguin, antarctic_fur_seal, fur_seal, leopard_seal]
    alert_radius_m: 50
    min_altitude_m: 30
    max_approach_speed_m_s: 2
    forbid_descent: true
    overflight_allowed: true
    provenance: "Krause et al. 2021 Front. Mar. Sci. doi 10.3389/fmars.2021.648772 (overflights at 30 m did not differ from control periods)"
    confidence: medium
  weddell_seal:
    group: seals
    aliases: [leptonychotes_weddellii]
    alert_radius_m: 50
    min_altitude_m: 30
    max_approach_speed_m_s: 2
    forbid_descent: true
    overflight_allowed: true
    provenance: "Laborie et al. 2021 J. Exp. Mar. Biol. Ecol. doi 10.1016/j.jembe.2020.151509 (88 % little or no reaction at 25/20/15 m)"
    confidence: medium
  harbour_grey_seal:
    group: seals
    aliases: [harbour_seal, harbor_seal, grey_seal, gray_seal, phoca_vitulina, halichoerus_grypus]
    alert_radius_m: 100
    min_altitude_m: 70
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "Stepien et al. 2024 Front. Mar. Sci. doi 10.3389/fmars.2024.1411292 (responses from 70 m down); Cornwall Seal Group asks 100 m"
    confidence: medium
    notes: "haul-outs; leave an escape route to the water"
  bottlenose_dolphin:
    group: cetaceans
    aliases: [dolphin, tursiops_truncatus, tursiops_aduncus]
    alert_radius_m: 100
    min_altitude_m: 30
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "Fettermann et al. 2019 Sci. Rep. doi 10.1038/s41598-019-44976-9 (reactions at 10 m, not at 25-40 m); Ramos et al. 2018 Front. Mar. Sci. doi 10.3389/fmars.2018.00316; radius from the NSW/QLD 100 m rule"
    confidence: medium
    legal: "NSW/QLD: drones >= 100 m from dolphins, no hovering over, no head-on approach (NSW Biodiversity Conservation Regulation 2017, via secondary sources)"
  manatee:
    group: sirenians
    aliases: [antillean_manatee, trichechus_manatus]
    alert_radius_m: 150
    min_altitude_m: 120
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "Ramos et al. 2018 Front. Mar. Sci. doi 10.3389/fmars.2018.00316 (fled at 6-104 m; following kept setting off evasion); 150 m is the research file's margin"
    confidence: low
    notes: "never pursue"

  # --- Legal floors (override the science) -----------------------------------------
  humpback_hawaii:
    group: whales
    aliases: [humpback_whale_hawaii]
    alert_radius_m: 305
    min_altitude_m: 305
    sphere: true
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "50 CFR 216/222 humpback approach rule, Fed. Reg. 2016-21277 (no aircraft within 1,000 ft = 304.8 m of a humpback whale within 200 nm of Hawaii; no approach by interception)"
    confidence: high
    legal: "1,000 ft (304.8 m) in any direction, rounded up to 305 m; approach by interception forbidden"
  whale_nsw_qld:
    group: whales
    aliases: [whale_nsw, whale_qld]
    alert_radius_m: 100
    min_altitude_m: 100
    sphere: true
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "Guardian Australia 2024-06-12 [secondary]; NSW Biodiversity Conservation Regulation 2017 as quoted by andyhutchinson.com.au [secondary]"
    confidence: high
    legal: "NSW and Queensland: drones >= 100 m from whales; no hovering over, no head-on approach"
  whale_sa_tas_wa:
    group: whales
    aliases: [whale_sa, whale_tas, whale_wa]
    alert_radius_m: 300
    min_altitude_m: 300
    sphere: true
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "Guardian Australia 2024-06-12 [secondary]; WA Close Season notice for marine mammals (300 m for any drone)"
    confidence: high
    legal: "South Australia, Tasmania, Western Australia: 300 m (SA helicopters 500 m, and CASA counts multirotors as helicopters)"
  whale_vic:
    group: whales
    aliases: [whale_victoria]
    alert_radius_m: 500
    min_altitude_m: 500
    sphere: true
    max_approach_speed_m_s: 2
    forbid_descent: true
    provenance: "Guardian Australia 2024-06-12 [secondary]"
    confidence: high
    legal: "Victoria: 500 m"
