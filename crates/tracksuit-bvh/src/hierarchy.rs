//! [`HierarchyParser`]: the `HIERARCHY` section of BVH text.

use std::collections::HashSet;

use glam::Vec3;

use crate::channel::Channel;
use crate::error::{BvhError, ParseErrorKind};
use crate::joint::BvhJoint;
use crate::limits::{MAX_JOINTS, MAX_TOKEN_BYTES};
use crate::parse::{bounded, parse_finite_f32};
use crate::tokens::TokenCursor;

/// The most channels a joint can have (each of the six at most once).
const MAX_CHANNELS: usize = 6;

/// Parses `HIERARCHY` up to and including the `MOTION` keyword, without recursion.
pub(crate) struct HierarchyParser<'a> {
    /// Tokens of the text.
    cursor: TokenCursor<'a>,
    /// File name for error messages.
    source_name: &'a str,
    /// Joints found so far, in file order.
    joints: Vec<BvhJoint>,
    /// The names of `joints`, to refuse a second joint of the same name.
    joint_names: HashSet<String>,
    /// Blocks opened and not yet closed, innermost last.
    open_blocks: Vec<Block>,
}

/// A `{ ... }` block being read.
enum Block {
    /// A `ROOT` or `JOINT` block.
    Joint {
        index: usize,
        has_offset: bool,
        has_channels: bool,
    },
    /// An `End Site` block of joint `owner`.
    EndSite { owner: usize, offset: Option<Vec3> },
}

/// The words `HIERARCHY` may contain.
#[derive(Clone, Copy, PartialEq)]
enum Keyword {
    Hierarchy,
    Root,
    Joint,
    End,
    Offset,
    Channels,
    Motion,
    Open,
    Close,
}

impl Keyword {
    /// The keyword `token` spells (case-insensitive), if any.
    fn of(token: &str) -> Option<Keyword> {
        const WORDS: [(&str, Keyword); 9] = [
            ("HIERARCHY", Keyword::Hierarchy),
            ("ROOT", Keyword::Root),
            ("JOINT", Keyword::Joint),
            ("End", Keyword::End),
            ("OFFSET", Keyword::Offset),
            ("CHANNELS", Keyword::Channels),
            ("MOTION", Keyword::Motion),
            ("{", Keyword::Open),
            ("}", Keyword::Close),
        ];
        WORDS
            .iter()
            .find(|(word, _)| word.eq_ignore_ascii_case(token))
            .map(|&(_, keyword)| keyword)
    }
}

impl<'a> HierarchyParser<'a> {
    /// Parses the hierarchy of `text`; returns the joints and the cursor just after `MOTION`.
    pub(crate) fn parse(
        text: &'a str,
        source_name: &'a str,
    ) -> Result<(Vec<BvhJoint>, TokenCursor<'a>), BvhError> {
        let mut parser = HierarchyParser {
            cursor: TokenCursor::new(text),
            source_name,
            joints: Vec::new(),
            joint_names: HashSet::new(),
            open_blocks: Vec::new(),
        };
        parser.expect_header()?;
        while !parser.step()? {}
        Ok((parser.joints, parser.cursor))
    }

    /// A parse error at the current line.
    fn error(&self, kind: ParseErrorKind) -> BvhError {
        BvhError::Parse {
            source_name: self.source_name.to_owned(),
            line: self.cursor.line_number(),
            kind,
        }
    }

    /// Reads the `HIERARCHY` keyword.
    fn expect_header(&mut self) -> Result<(), BvhError> {
        match self.cursor.next_token() {
            None => Err(self.error(ParseErrorKind::EmptyFile)),
            Some(token) if Keyword::of(token) == Some(Keyword::Hierarchy) => Ok(()),
            Some(token) => Err(self.unexpected("HIERARCHY", token)),
        }
    }

    /// An [`ParseErrorKind::Unexpected`] error.
    fn unexpected(&self, expected: &'static str, found: &str) -> BvhError {
        self.error(ParseErrorKind::Unexpected {
            expected,
            found: bounded(found),
        })
    }

    /// Handles one token; returns `true` once `MOTION` has been read.
    fn step(&mut self) -> Result<bool, BvhError> {
        let Some(token) = self.cursor.next_token() else {
            return Err(self.error(self.truncation()));
        };
        match Keyword::of(token) {
            None => Err(self.error(ParseErrorKind::UnknownKeyword {
                keyword: bounded(token),
            })),
            Some(keyword) if self.open_blocks.is_empty() => self.top_level(keyword, token),
            Some(keyword) => self.in_block(keyword, token).map(|()| false),
        }
    }

    /// What is missing when the text ends inside the hierarchy.
    fn truncation(&self) -> ParseErrorKind {
        match self.open_blocks.last() {
            None if !self.joints.is_empty() => ParseErrorKind::MissingMotion,
            None => ParseErrorKind::TruncatedHierarchy { expected: "ROOT" },
            Some(Block::Joint { .. }) => ParseErrorKind::TruncatedHierarchy {
                expected: "`}` closing a joint",
            },
            Some(Block::EndSite { .. }) => ParseErrorKind::TruncatedHierarchy {
                expected: "`}` closing an End Site",
            },
        }
    }

    /// Handles a keyword outside every block: `ROOT` or `MOTION`.
    fn top_level(&mut self, keyword: Keyword, token: &str) -> Result<bool, BvhError> {
        match keyword {
            Keyword::Root if !self.joints.is_empty() => Err(self.error(ParseErrorKind::SecondRoot)),
            Keyword::Root => self.open_joint(None).map(|()| false),
            Keyword::Motion if self.joints.is_empty() => Err(self.unexpected("ROOT", token)),
            Keyword::Motion => self.finish_motion_line().map(|()| true),
            Keyword::Close | Keyword::Open => {
                let detail = format!("`{}` outside any joint", bounded(token));
                Err(self.error(ParseErrorKind::UnbalancedBraces { detail }))
            }
            _ => Err(self.unexpected("ROOT or MOTION", token)),
        }
    }

    /// Checks that nothing follows `MOTION` on its line.
    fn finish_motion_line(&mut self) -> Result<(), BvhError> {
        match self.cursor.rest_of_line().next() {
            Some(extra) => Err(self.unexpected("end of line after MOTION", extra)),
            None => Ok(()),
        }
    }

    /// Handles a keyword inside a joint or End Site block.
    fn in_block(&mut self, keyword: Keyword, token: &str) -> Result<(), BvhError> {
        let in_end_site = matches!(self.open_blocks.last(), Some(Block::EndSite { .. }));
        match keyword {
            Keyword::Offset => self.read_offset(),
            Keyword::Close => self.close_block(),
            Keyword::Channels if !in_end_site => self.read_channels(),
            Keyword::Joint if !in_end_site => {
                let parent = self.current_joint();
                self.open_joint(parent)
            }
            Keyword::End if !in_end_site => self.open_end_site(),
            Keyword::Motion | Keyword::Open => {
                let detail = format!(
                    "`{token}` with {} block(s) still open",
                    self.open_blocks.len()
                );
                Err(self.error(ParseErrorKind::UnbalancedBraces { detail }))
            }
            _ if in_end_site => Err(self.unexpected("OFFSET or `}` in End Site", token)),
            _ => Err(self.unexpected("OFFSET, CHANNELS, JOINT, End Site or `}`", token)),
        }
    }

    /// Index of the joint whose block is innermost.
    fn current_joint(&self) -> Option<usize> {
        match self.open_blocks.last() {
            Some(&Block::Joint { index, .. }) => Some(index),
            Some(&Block::EndSite { owner, .. }) => Some(owner),
            None => None,
        }
    }

    /// Reads a joint's name (rest of the line) and its `{`, and opens its block.
    fn open_joint(&mut self, parent: Option<usize>) -> Result<(), BvhError> {
        // A longer name is refused below; this bounds the words kept from a hostile line.
        let mut words: Vec<&str> = self.cursor.rest_of_line().take(MAX_TOKEN_BYTES).collect();
        let brace_on_name_line = words.last() == Some(&"{");
        if brace_on_name_line {
            words.pop();
        }
        if words.is_empty() {
            return Err(self.unexpected("joint name", "end of line"));
        }
        if self.joints.len() >= MAX_JOINTS {
            return Err(self.error(ParseErrorKind::TooManyJoints));
        }
        let name = words.join(" ");
        if name.len() > MAX_TOKEN_BYTES {
            return Err(self.error(ParseErrorKind::TokenTooLong {
                token: bounded(&name),
            }));
        }
        if !self.joint_names.insert(name.clone()) {
            return Err(self.error(ParseErrorKind::DuplicateJointName { name }));
        }
        if !brace_on_name_line {
            self.expect_open_brace()?;
        }
        self.open_blocks.push(Block::Joint {
            index: self.joints.len(),
            has_offset: false,
            has_channels: false,
        });
        self.joints.push(BvhJoint {
            name,
            parent,
            offset: Vec3::ZERO,
            channels: Vec::new(),
            end_site: None,
        });
        Ok(())
    }

    /// Reads `Site` and `{` after `End`, and opens the End Site block.
    fn open_end_site(&mut self) -> Result<(), BvhError> {
        let Some(owner) = self.current_joint() else {
            return Err(self.unexpected("JOINT", "End"));
        };
        let has_end_site = self
            .joints
            .get(owner)
            .is_some_and(|joint| joint.end_site.is_some());
        match self.cursor.next_token() {
            Some(word) if word.eq_ignore_ascii_case("Site") => {}
            Some(word) => return Err(self.unexpected("Site after End", word)),
            None => return Err(self.error(ParseErrorKind::TruncatedHierarchy { expected: "Site" })),
        }
        if has_end_site {
            return Err(self.error(ParseErrorKind::DuplicateField { field: "End Site" }));
        }
        self.expect_open_brace()?;
        self.open_blocks.push(Block::EndSite {
            owner,
            offset: None,
        });
        Ok(())
    }

    /// Reads a `{`.
    fn expect_open_brace(&mut self) -> Result<(), BvhError> {
        match self.cursor.next_token() {
            Some("{") => Ok(()),
            Some(token) => Err(self.unexpected("`{`", token)),
            None => Err(self.error(ParseErrorKind::TruncatedHierarchy { expected: "`{`" })),
        }
    }

    /// Reads the three numbers of an `OFFSET` line into the innermost block.
    fn read_offset(&mut self) -> Result<(), BvhError> {
        let offset = self.read_vec3()?;
        let duplicate = match self.open_blocks.last_mut() {
            Some(Block::Joint {
                index, has_offset, ..
            }) => {
                let index = *index;
                let duplicate = std::mem::replace(has_offset, true);
                if let Some(joint) = self.joints.get_mut(index) {
                    joint.offset = offset;
                }
                duplicate
            }
            Some(Block::EndSite { offset: slot, .. }) => slot.replace(offset).is_some(),
            None => false,
        };
        if duplicate {
            return Err(self.error(ParseErrorKind::DuplicateField { field: "OFFSET" }));
        }
        Ok(())
    }

    /// Reads exactly three finite numbers from the rest of the line.
    fn read_vec3(&mut self) -> Result<Vec3, BvhError> {
        let words: Vec<&str> = self.cursor.rest_of_line().take(4).collect();
        let [x, y, z] = words.as_slice() else {
            return Err(self.unexpected("3 numbers after OFFSET", &words.join(" ")));
        };
        let parse = |word: &str| parse_finite_f32(word).map_err(|kind| self.error(kind));
        Ok(Vec3::new(parse(x)?, parse(y)?, parse(z)?))
    }

    /// Reads a `CHANNELS` line into the innermost joint.
    fn read_channels(&mut self) -> Result<(), BvhError> {
        let mut words = self.cursor.rest_of_line();
        let declared = words.next().unwrap_or("");
        // More than the six channels is an error; this bounds the words kept.
        let names: Vec<&str> = words.take(MAX_TOKEN_BYTES).collect();
        let count = declared
            .parse::<usize>()
            .ok()
            .filter(|&count| count <= MAX_CHANNELS && count == names.len());
        if count.is_none() {
            let kind = ParseErrorKind::BadChannelCount {
                declared: bounded(declared),
                listed: names.len(),
            };
            return Err(self.error(kind));
        }
        let channels = self.parse_channel_names(&names)?;
        let Some(Block::Joint {
            index,
            has_channels,
            ..
        }) = self.open_blocks.last_mut()
        else {
            return Ok(());
        };
        let index = *index;
        if std::mem::replace(has_channels, true) {
            return Err(self.error(ParseErrorKind::DuplicateField { field: "CHANNELS" }));
        }
        if let Some(joint) = self.joints.get_mut(index) {
            joint.channels = channels;
        }
        Ok(())
    }

    /// Parses channel names, rejecting unknown and repeated ones.
    fn parse_channel_names(&self, names: &[&str]) -> Result<Vec<Channel>, BvhError> {
        let mut channels = Vec::with_capacity(names.len());
        for &name in names {
            let Some(channel) = Channel::from_keyword(name) else {
                return Err(self.error(ParseErrorKind::UnknownChannel {
                    name: bounded(name),
                }));
            };
            if channels.contains(&channel) {
                return Err(self.error(ParseErrorKind::DuplicateChannel {
                    name: channel.keyword(),
                }));
            }
            channels.push(channel);
        }
        Ok(channels)
    }

    /// Closes the innermost block, checking that it had an `OFFSET`.
    fn close_block(&mut self) -> Result<(), BvhError> {
        match self.open_blocks.pop() {
            Some(Block::Joint {
                has_offset: false,
                index,
                ..
            }) => {
                let joint = self
                    .joints
                    .get(index)
                    .map(|joint| joint.name.clone())
                    .unwrap_or_default();
                Err(self.error(ParseErrorKind::MissingOffset { joint }))
            }
            Some(Block::EndSite { offset: None, .. }) => {
                Err(self.error(ParseErrorKind::MissingOffset {
                    joint: "End Site".to_owned(),
                }))
            }
            Some(Block::EndSite { owner, offset }) => {
                if let Some(joint) = self.joints.get_mut(owner) {
                    joint.end_site = offset;
                }
                Ok(())
            }
            _ => Ok(()),
        }
    }
}
